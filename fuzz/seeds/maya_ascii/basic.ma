//Maya ASCII 2017ff05 scene
//Name: seed.ma
currentUnit -l centimeter -a degree -t film;
createNode transform -n "Nose";
	setAttr ".t" -type "double3" 0 0 4 ;
createNode transform -n "Chin";
	setAttr ".t" -type "double3" 0 0 4 ;
createNode animCurveTL -n "Nose_translateX";
	setAttr -s 5 ".ktv[0:4]" 0 4 0.4 4.1 0.8 4.2 1.2 4.3 1.6 4.4 ;
createNode animCurveTL -n "Nose_translateY";
	setAttr -s 5 ".ktv[0:4]" 0 5 0.4 5.1 0.8 5.2 1.2 5.3 1.6 5.4 ;
createNode animCurveTL -n "Nose_translateZ";
	setAttr -s 5 ".ktv[0:4]" 0 6 0.4 6.1 0.8 6.2 1.2 6.3 1.6 6.4 ;
createNode animCurveTL -n "Chin_translateX";
	setAttr -s 5 ".ktv[0:4]" 0 4 0.4 4.1 0.8 4.2 1.2 4.3 1.6 4.4 ;
createNode animCurveTL -n "Chin_translateY";
	setAttr -s 5 ".ktv[0:4]" 0 5 0.4 5.1 0.8 5.2 1.2 5.3 1.6 5.4 ;
createNode animCurveTL -n "Chin_translateZ";
	setAttr -s 5 ".ktv[0:4]" 0 6 0.4 6.1 0.8 6.2 1.2 6.3 1.6 6.4 ;
connectAttr "Nose_translateX.o" "Nose.tx";
connectAttr "Nose_translateY.o" "Nose.ty";
connectAttr "Nose_translateZ.o" "Nose.tz";
connectAttr "Chin_translateX.o" "Chin.tx";
connectAttr "Chin_translateY.o" "Chin.ty";
connectAttr "Chin_translateZ.o" "Chin.tz";
// End of seed.ma
