//Maya ASCII 2017ff05 scene
//Name: seed.ma
currentUnit -l mm -a degree -t ntsc;
createNode transform -n "head";
	setAttr ".t" -type "double3" 1 2 3 ;
createNode transform -n "Brow_L" -p "head";
	setAttr ".t" -type "double3" 0 0 6 ;
createNode transform -n "Brow_R" -p "head";
	setAttr ".t" -type "double3" 0 0 6 ;
createNode transform -n "Lip" -p "head";
	setAttr ".t" -type "double3" 0 0 3 ;
createNode animCurveTL -n "Brow_L_translateX";
	setAttr -s 4 ".ktv[0:3]" 0 4 1 4.1 2 4.2 3 4.3 ;
createNode animCurveTL -n "Brow_L_translateY";
	setAttr -s 4 ".ktv[0:3]" 0 5 1 5.1 2 5.2 3 5.3 ;
createNode animCurveTL -n "Brow_L_translateZ";
	setAttr -s 4 ".ktv[0:3]" 0 6 1 6.1 2 6.2 3 6.3 ;
createNode animCurveTL -n "Brow_R_translateX";
	setAttr -s 4 ".ktv[0:3]" 0 4 1 4.1 2 4.2 3 4.3 ;
createNode animCurveTL -n "Brow_R_translateY";
	setAttr -s 4 ".ktv[0:3]" 0 5 1 5.1 2 5.2 3 5.3 ;
createNode animCurveTL -n "Brow_R_translateZ";
	setAttr -s 4 ".ktv[0:3]" 0 6 1 6.1 2 6.2 3 6.3 ;
createNode animCurveTL -n "Lip_translateX";
	setAttr -s 4 ".ktv[0:3]" 0 4 1 4.1 2 4.2 3 4.3 ;
createNode animCurveTL -n "Lip_translateY";
	setAttr -s 4 ".ktv[0:3]" 0 5 1 5.1 2 5.2 3 5.3 ;
createNode animCurveTL -n "Lip_translateZ";
	setAttr -s 4 ".ktv[0:3]" 0 6 1 6.1 2 6.2 3 6.3 ;
connectAttr "Brow_L_translateX.o" "Brow_L.tx";
connectAttr "Brow_L_translateY.o" "Brow_L.ty";
connectAttr "Brow_L_translateZ.o" "Brow_L.tz";
connectAttr "Brow_R_translateX.o" "Brow_R.tx";
connectAttr "Brow_R_translateY.o" "Brow_R.ty";
connectAttr "Brow_R_translateZ.o" "Brow_R.tz";
connectAttr "Lip_translateX.o" "Lip.tx";
connectAttr "Lip_translateY.o" "Lip.ty";
connectAttr "Lip_translateZ.o" "Lip.tz";
// End of seed.ma
