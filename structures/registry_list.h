// The registered structures, one line each: SSV_STRUCTURE(name) adds the FormatEntry
// that structures/<name>/<name>_register.cpp defines as `ssv::register_<name>()`. The
// order is that of default structure lists and tables. Included only by registry.cpp.
SSV_STRUCTURE(svo)
SSV_STRUCTURE(svdag)
SSV_STRUCTURE(esvdag)
SSV_STRUCTURE(ussvdag)
SSV_STRUCTURE(ssvdag)
SSV_STRUCTURE(psvo)
SSV_STRUCTURE(cube48)
SSV_STRUCTURE(cube48pt)
SSV_STRUCTURE(cube48tr)
