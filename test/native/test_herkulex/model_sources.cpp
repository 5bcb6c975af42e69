// The servo model's sources, compiled into this suite: test/sim/models/ is host-only code, not
// a portable firmware source, so neither mk/native.mk nor `pio test -e native` builds it on
// its own. Including them here keeps one rule for both (the simulator compiles them itself).
#include "../../sim/models/herkulex_model.cpp"
#include "../../sim/models/herkulex_motion.cpp"
#include "../../sim/models/herkulex_servo.cpp"
