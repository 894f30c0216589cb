within BrakeSqueal.Components.FrictionLaws;
model Thesis "Eq. (5.5): mu = a1 V / (V^4 + alpha V^2 + beta) + (2 mu_d / pi) arctan(eta V); defaults: Fig. 5.3-5.4"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  // schema:thesis
  parameter BrakeSqueal.Units.SI.PerUnit a1 = 0.023 "Coefficient a1 of eq. (5.5)";
  parameter BrakeSqueal.Units.SI.PerUnit alpha = 100 "Coefficient alpha of eq. (5.5)";
  parameter BrakeSqueal.Units.SI.PerUnit beta = 0.0001 "Coefficient beta of eq. (5.5)";
  parameter BrakeSqueal.Units.SI.PerUnit eta = 1000 "Coefficient eta of the arctan term";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  // /schema
equation
  // schema-asserts:thesis
  assert(a1 >= 0, "contact.friction.a1 = " + String(a1) + " is invalid: must be >= 0");
  assert(a1 < 0 or (a1 >= 0 and a1 <= 1e+30), "contact.friction.a1 = " + String(a1) + " is invalid: must lie in [0, 1e+30]");
  assert(alpha >= 0, "contact.friction.alpha = " + String(alpha) + " is invalid: must be >= 0");
  assert(alpha < 0 or (alpha >= 0 and alpha <= 1e+30), "contact.friction.alpha = " + String(alpha) + " is invalid: must lie in [0, 1e+30]");
  assert(beta > 0, "contact.friction.beta = " + String(beta) + " is invalid: must be > 0");
  assert(beta <= 0 or (beta >= 1e-30 and beta <= 1e+30), "contact.friction.beta = " + String(beta) + " is invalid: must lie in [1e-30, 1e+30]");
  assert(eta > 0, "contact.friction.eta = " + String(eta) + " is invalid: must be > 0");
  assert(eta <= 0 or (eta >= 1e-30 and eta <= 1e+30), "contact.friction.eta = " + String(eta) + " is invalid: must lie in [1e-30, 1e+30]");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient < 0 or (dynamic_coefficient >= 0 and dynamic_coefficient <= 10), "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must lie in [0, 10]");
  // /schema
  mu = BrakeSqueal.Functions.thesisFriction(V, a1, alpha, beta, eta, dynamic_coefficient);
end Thesis;
