within BrakeSqueal.Components.FrictionLaws;
model Stribeck "Eq. (1.5) with sgn(V) smoothed to tanh(V / eps)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  // schema:stribeck
  parameter BrakeSqueal.Units.SI.PerUnit static_coefficient = 0.2 "Static friction coefficient mu_s";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit stribeck_velocity = 0.05 "Stribeck velocity v_s (normalised)";
  parameter BrakeSqueal.Units.SI.PerUnit exponent = 2 "Stribeck exponent delta";
  parameter BrakeSqueal.Units.SI.PerUnit viscous_coefficient = 0 "Viscous coefficient mu_v";
  parameter BrakeSqueal.Units.SI.PerUnit smoothing = 0.001 "V over which sgn(V) is smoothed (tanh)";
  // /schema
equation
  // schema-asserts:stribeck
  assert(static_coefficient >= 0, "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must be >= 0");
  assert(static_coefficient < 0 or (static_coefficient >= 0 and static_coefficient <= 10), "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must lie in [0, 10]");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient < 0 or (dynamic_coefficient >= 0 and dynamic_coefficient <= 10), "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must lie in [0, 10]");
  assert(stribeck_velocity > 0, "contact.friction.stribeck_velocity = " + String(stribeck_velocity) + " is invalid: must be > 0");
  assert(stribeck_velocity <= 0 or (stribeck_velocity >= 1e-30 and stribeck_velocity <= 1e+30), "contact.friction.stribeck_velocity = " + String(stribeck_velocity) + " is invalid: must lie in [1e-30, 1e+30]");
  assert(exponent > 0 and exponent <= 100, "contact.friction.exponent = " + String(exponent) + " is invalid: must lie in (0, 100]");
  assert(viscous_coefficient >= 0, "contact.friction.viscous_coefficient = " + String(viscous_coefficient) + " is invalid: must be >= 0");
  assert(viscous_coefficient < 0 or (viscous_coefficient >= 0 and viscous_coefficient <= 10), "contact.friction.viscous_coefficient = " + String(viscous_coefficient) + " is invalid: must lie in [0, 10]");
  assert(smoothing > 0, "contact.friction.smoothing = " + String(smoothing) + " is invalid: must be > 0");
  assert(smoothing <= 0 or (smoothing >= 1e-30 and smoothing <= 1e+30), "contact.friction.smoothing = " + String(smoothing) + " is invalid: must lie in [1e-30, 1e+30]");
  // /schema
  mu = BrakeSqueal.Functions.stribeckFriction(V, static_coefficient, dynamic_coefficient, stribeck_velocity,
    exponent, viscous_coefficient, smoothing);
end Stribeck;
