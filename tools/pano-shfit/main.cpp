// pano-shfit: the SH-only name of pano-fit (DESIGN.md: "pano-shfit: the SH-only name"). The
// same program and options; --basis defaults to sh either way.
#define PANO_FIT_TOOL "pano-shfit"
#include "../pano-fit/main.cpp"
