#pragma once
// How a contact node's state moves over its step (see ContactActionModel).

namespace runtime {

enum class Integrator { SemiImplicitEuler, RK4 };

}  // namespace runtime
