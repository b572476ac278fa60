//Maya ASCII 2017ff05 scene
currentUnit -l cm -t 1e308fps;
createNode transform -n "A";
createNode animCurveTL -n "cx";
	setAttr -s 2 ".ktv[0:1]" 0 1 0.5 2 ;
connectAttr "cx.o" "A.tx";
// End of x.ma
