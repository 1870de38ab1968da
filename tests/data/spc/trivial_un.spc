ENV: x;
SYS: y;

ENVINIT:x;
ENVTRANS:;
ENVGOAL:[]<>x;

SYSINIT:;
SYSTRANS:[](x' -> !y');
SYSGOAL:[]<>(y&x);
