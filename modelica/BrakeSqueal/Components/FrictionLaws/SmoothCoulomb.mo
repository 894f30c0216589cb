within BrakeSqueal.Components.FrictionLaws;
model SmoothCoulomb "mu = mu_d tanh(V / eps)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit smoothing = 1e-3 "Smoothing width eps";
equation
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(smoothing > 0, "contact.friction.smoothing = " + String(smoothing) + " is invalid: must be > 0");
  mu = BrakeSqueal.Functions.smoothCoulombFriction(V, dynamic_coefficient, smoothing);
end SmoothCoulomb;
