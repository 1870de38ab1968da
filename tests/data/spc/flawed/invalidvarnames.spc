SYS: y[ [0,2];
