#pragma once
/// \file shape_json.h
/// The JSON codecs live in the io layer (link conformod::io): conformod/io/shape_json.h.
#include "conformod/io/shape_json.h"
