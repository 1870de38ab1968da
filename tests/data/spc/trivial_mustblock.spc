ENV: x;
SYS: y;

ENVGOAL: []<> x & !y
& []<> x & y;

SYSGOAL: []<> False;
