#pragma once

// For the files whose AVX-512 intrinsics GCC 12 warns about: it reports the "undefined" operand
// inside them (the upper half of a widening cast, say) as (maybe) read uninitialised. The
// warnings stay off for the rest of the including file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
