within BrakeSqueal.Components.FrictionLaws;
model PilipchukIbrahim "Eq. (1.6): mu = [mu_d + (mu_s - mu_d) / cosh(alpha V)] tanh(beta V)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  parameter BrakeSqueal.Units.SI.PerUnit static_coefficient = 0.2 "Static friction coefficient mu_s";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit alpha = 100.0 "Decay coefficient alpha";
  parameter BrakeSqueal.Units.SI.PerUnit beta = 1000.0 "Steepness beta";
equation
  assert(static_coefficient >= 0, "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(alpha > 0, "contact.friction.alpha = " + String(alpha) + " is invalid: must be > 0");
  assert(beta > 0, "contact.friction.beta = " + String(beta) + " is invalid: must be > 0");
  mu = BrakeSqueal.Functions.pilipchukIbrahimFriction(V, static_coefficient, dynamic_coefficient, alpha, beta);
end PilipchukIbrahim;
