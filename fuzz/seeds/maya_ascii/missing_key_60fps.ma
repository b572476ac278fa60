//Maya ASCII 2017ff05 scene
//Name: seed.ma
currentUnit -l m -a degree -t 60fps;
createNode transform -n "A";
	setAttr ".t" -type "double3" 0 0 1 ;
createNode animCurveTL -n "A_translateX";
	setAttr -s 6 ".ktv[0:5]" 0 4 1 4.1 2 4.2 3 4.3 4 4.4 5 4.5 ;
createNode animCurveTL -n "A_translateY";
	setAttr -s 5 ".ktv[0:4]" 0 5 1 5.1 3 5.3 4 5.4 5 5.5 ;
createNode animCurveTL -n "A_translateZ";
	setAttr -s 6 ".ktv[0:5]" 0 6 1 6.1 2 6.2 3 6.3 4 6.4 5 6.5 ;
connectAttr "A_translateX.o" "A.tx";
connectAttr "A_translateY.o" "A.ty";
connectAttr "A_translateZ.o" "A.tz";
// End of seed.ma
