//Maya ASCII 2017ff05 scene
currentUnit -l m -t film;
createNode transform -n "A";
createNode animCurveTL -n "cx";
	setAttr -s 2 ".ktv[0:1]" 0 1e308 0.4 2 ;
connectAttr "cx.o" "A.tx";
// End of x.ma
