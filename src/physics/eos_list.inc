// The registered equations of state, in the order -help and messages list them: REGISTER(NAME) for the
// EosType that src/physics/eos_NAME.cpp defines as NAME_eos(). To add one, write its file and one line here.
REGISTER(mie_gruneisen)
REGISTER(ideal_gas)
