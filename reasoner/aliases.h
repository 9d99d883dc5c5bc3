// The type_aliases table moved to db/aliases.h (issue 16). These names stay until the
// Prolog layer (prolog/learn4pl.cpp) calls db::resolve_type itself; nothing else uses them.
#pragma once

#include "db/aliases.h"

namespace placekb::reasoner {

using db::resolve_type;

}  // namespace placekb::reasoner
