// The registered yield models, in the order -help and messages list them: REGISTER(NAME) for the
// YieldModelType that src/physics/yield_NAME.cpp defines as NAME_yield_model(). To add one, write
// its file and one line here.
REGISTER(report)
REGISTER(steinberg_guinan)
REGISTER(johnson_cook)
