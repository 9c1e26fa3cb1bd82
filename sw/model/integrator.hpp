#pragma once

namespace rheosim {

// The time-stepping schemes of model.md ("Time integration").
enum class Integrator { semi_implicit_euler, rk4 };

const char* to_string(Integrator integrator);

}  // namespace rheosim
