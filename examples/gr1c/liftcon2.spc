ENV: b1 b2;
SYS: f1 f2;

ENVINIT: !b1 & !b2;
ENVTRANS:
  [](((b1 & f1) -> !b1') & ((b1 & !f1) -> b1'))
& [](((b2 & f2) -> !b2') & ((b2 & !f2) -> b2'));
ENVGOAL:;


SYSINIT: f1 & !f2;
SYSTRANS:
  [](((f1 & f2')) -> (b1 | b2))
& [](!(f1 & f2))
& [](f1 -> (f1' | f2'))
& [](f2 -> (f1' | f2'));
SYSGOAL:
  []<>(f1 | b1 | b2)
& []<>(b1 -> f1)
& []<>(b2 -> f2);
