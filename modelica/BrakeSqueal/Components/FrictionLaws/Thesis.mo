within BrakeSqueal.Components.FrictionLaws;
model Thesis "Eq. (5.5): mu = a1 V / (V^4 + alpha V^2 + beta) + (2 mu_d / pi) arctan(eta V); defaults: Fig. 5.3-5.4"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  parameter BrakeSqueal.Units.SI.PerUnit a1 = 0.023 "Coefficient a1";
  parameter BrakeSqueal.Units.SI.PerUnit alpha = 100.0 "Coefficient alpha";
  parameter BrakeSqueal.Units.SI.PerUnit beta = 1e-4 "Coefficient beta";
  parameter BrakeSqueal.Units.SI.PerUnit eta = 1000.0 "Coefficient eta";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
equation
  assert(a1 >= 0, "contact.friction.a1 = " + String(a1) + " is invalid: must be >= 0");
  assert(alpha >= 0, "contact.friction.alpha = " + String(alpha) + " is invalid: must be >= 0");
  assert(beta > 0, "contact.friction.beta = " + String(beta) + " is invalid: must be > 0");
  assert(eta > 0, "contact.friction.eta = " + String(eta) + " is invalid: must be > 0");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  mu = BrakeSqueal.Functions.thesisFriction(V, a1, alpha, beta, eta, dynamic_coefficient);
end Thesis;
