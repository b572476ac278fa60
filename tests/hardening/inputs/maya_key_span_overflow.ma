//Maya ASCII
createNode transform -n "Nose";
createNode animCurveTL -n "cx";
	setAttr -s 2 ".ktv[0:1]" -1e308 4 1e308 4.1 ;
connectAttr "cx.o" "Nose.tx";
// End of maya_key_span_overflow.ma
