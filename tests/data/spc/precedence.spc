# Written for mrsynth's tests (not from gr1c): the answer depends on gr1c's precedence.
# gr1c gives & and | one level, associating to the left, so the safety below is
#   ((a' | b') & c')     -- c' always holds, the goal []<>!c never: UNREALIZABLE.
# Read with C's precedence, a' | (b' & c'), the system could clear c whenever the
# environment raises a (which it does infinitely often): that reading is realizable.
ENV: a;
SYS: b c;
ENVGOAL: []<>a;
SYSTRANS: [](a' | b' & c');
SYSGOAL: []<>!c;
