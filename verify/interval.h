#pragma once
/// @file Interval arithmetic for the verifier: the implementation lives in
/// automata/interval.h (namespace mdle::interval, so the executor can enclose
/// interrupt conditions too); mdle::verify re-exports all of it, so
/// verify::Interval, verify::Sin, verify::IBox, ... name the same entities.

#include "automata/interval.h"

namespace mdle::verify {
using namespace ::mdle::interval;  // NOLINT(google-build-using-namespace): a re-export
}  // namespace mdle::verify
