// Compile-time check of the golden vectors (golden_vectors.hpp). Part of ge_proto so that
// every toolchain that builds the codec, arm-none-eabi included, proves it byte-exact.
#include "proto/golden_vectors.hpp"

static_assert(ge::proto::golden::all_golden_vectors_hold(),
              "proto codec does not reproduce the golden byte vectors (proto/golden_vectors.hpp)");
