ENVINIT:x;
ENVTRANS:;
ENVGOAL:[]<>x;

SYSINIT:y;
SYSTRANS:;
SYSGOAL:[]<>(y&x)
& []<>(!y);
