within BrakeSqueal.Components.FrictionLaws;
model Stribeck "Eq. (1.5) with sgn(V) smoothed to tanh(V / eps)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  parameter BrakeSqueal.Units.SI.PerUnit static_coefficient = 0.2 "Static friction coefficient mu_s";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit stribeck_velocity = 0.05 "Stribeck velocity v_s (normalised)";
  parameter BrakeSqueal.Units.SI.PerUnit exponent = 2.0 "Stribeck exponent delta";
  parameter BrakeSqueal.Units.SI.PerUnit viscous_coefficient = 0.0 "Viscous coefficient mu_v";
  parameter BrakeSqueal.Units.SI.PerUnit smoothing = 1e-3 "Smoothing width of sgn(V)";
equation
  assert(static_coefficient >= 0, "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(stribeck_velocity > 0, "contact.friction.stribeck_velocity = " + String(stribeck_velocity) + " is invalid: must be > 0");
  assert(exponent > 0, "contact.friction.exponent = " + String(exponent) + " is invalid: must be > 0");
  assert(smoothing > 0, "contact.friction.smoothing = " + String(smoothing) + " is invalid: must be > 0");
  mu = BrakeSqueal.Functions.stribeckFriction(V, static_coefficient, dynamic_coefficient, stribeck_velocity,
    exponent, viscous_coefficient, smoothing);
end Stribeck;
