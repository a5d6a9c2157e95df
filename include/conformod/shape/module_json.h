#pragma once
/// \file module_json.h
/// The JSON codecs live in the io layer (link conformod::io): conformod/io/module_json.h.
#include "conformod/io/module_json.h"
