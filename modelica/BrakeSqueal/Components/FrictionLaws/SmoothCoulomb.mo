within BrakeSqueal.Components.FrictionLaws;
model SmoothCoulomb "mu = mu_d tanh(V / eps)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  // schema:smoothed_coulomb
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit smoothing = 0.001 "V over which sgn(V) is smoothed (tanh)";
  // /schema
equation
  // schema-asserts:smoothed_coulomb
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient < 0 or (dynamic_coefficient >= 0 and dynamic_coefficient <= 10), "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must lie in [0, 10]");
  assert(smoothing > 0, "contact.friction.smoothing = " + String(smoothing) + " is invalid: must be > 0");
  assert(smoothing <= 0 or (smoothing >= 1e-30 and smoothing <= 1e+30), "contact.friction.smoothing = " + String(smoothing) + " is invalid: must lie in [1e-30, 1e+30]");
  // /schema
  mu = BrakeSqueal.Functions.smoothCoulombFriction(V, dynamic_coefficient, smoothing);
end SmoothCoulomb;
