#pragma once
// The preset keys every second-order kind's table shares ([dust], [leaves]): the scheme, its
// Newmark parameters, the guard on the unstable common-explicit scheme, and the implicit solves'
// Newton settings. One reader, so the kinds cannot drift apart in names, ranges or messages.
//
// | key               | type    | default        | range        | meaning                                   |
// |-------------------|---------|----------------|--------------|-------------------------------------------|
// | integrator        | string  | the kind's     | second_order_scheme.h names | the second-order scheme    |
// | newmark_beta      | number  | 0.25           | [0, 0.5]     | β of integrator = "newmark" (an error otherwise) |
// | newmark_gamma     | number  | 0.5            | [0, 1]       | γ of integrator = "newmark" (an error otherwise) |
// | allow_unstable    | bool    | false          |              | permits "common-explicit"                 |
// | newton_tolerance  | number  | 1e-4           | [1e-12, 0.1] | implicit solves: relative velocity change to stop |
// | newton_iterations | integer | 8              | [1, 100]     | implicit solves: iteration cap            |
#include "engine/sim/schemes/implicit_solve.h"
#include "engine/sim/schemes/second_order_scheme.h"

namespace windfx {

class PresetTable;

struct SecondOrderKeys {
    SecondOrderMethod method;
    bool allowUnstable = false;
    NewtonSettings newton;
};

/// Reads the shared keys of a second-order kind's table over `fallback`; throws InputError naming
/// the key for a refused scheme or Newmark parameters given to another scheme.
SecondOrderKeys parseSecondOrderKeys(const PresetTable& table, const SecondOrderKeys& fallback);

}  // namespace windfx
