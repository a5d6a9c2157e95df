// Library-internal: the one secondsSince (conformod/elapsed.h), as detail::secondsSince.
#pragma once

#include "conformod/elapsed.h"
