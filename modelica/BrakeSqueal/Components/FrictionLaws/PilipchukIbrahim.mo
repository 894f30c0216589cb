within BrakeSqueal.Components.FrictionLaws;
model PilipchukIbrahim "Eq. (1.6): mu = [mu_d + (mu_s - mu_d) / cosh(alpha V)] tanh(beta V)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  // schema:pilipchuk_ibrahim
  parameter BrakeSqueal.Units.SI.PerUnit static_coefficient = 0.2 "Static friction coefficient mu_s";
  parameter BrakeSqueal.Units.SI.PerUnit dynamic_coefficient = 0.15 "Dynamic friction coefficient mu_d";
  parameter BrakeSqueal.Units.SI.PerUnit alpha = 100 "Decay rate alpha of the static excess";
  parameter BrakeSqueal.Units.SI.PerUnit beta = 1000 "Steepness beta of tanh(beta V)";
  // /schema
equation
  // schema-asserts:pilipchuk_ibrahim
  assert(static_coefficient >= 0, "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must be >= 0");
  assert(static_coefficient < 0 or (static_coefficient >= 0 and static_coefficient <= 10), "contact.friction.static_coefficient = " + String(static_coefficient) + " is invalid: must lie in [0, 10]");
  assert(dynamic_coefficient >= 0, "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must be >= 0");
  assert(dynamic_coefficient < 0 or (dynamic_coefficient >= 0 and dynamic_coefficient <= 10), "contact.friction.dynamic_coefficient = " + String(dynamic_coefficient) + " is invalid: must lie in [0, 10]");
  assert(alpha > 0, "contact.friction.alpha = " + String(alpha) + " is invalid: must be > 0");
  assert(alpha <= 0 or (alpha >= 1e-30 and alpha <= 1e+30), "contact.friction.alpha = " + String(alpha) + " is invalid: must lie in [1e-30, 1e+30]");
  assert(beta > 0, "contact.friction.beta = " + String(beta) + " is invalid: must be > 0");
  assert(beta <= 0 or (beta >= 1e-30 and beta <= 1e+30), "contact.friction.beta = " + String(beta) + " is invalid: must lie in [1e-30, 1e+30]");
  // /schema
  mu = BrakeSqueal.Functions.pilipchukIbrahimFriction(V, static_coefficient, dynamic_coefficient, alpha, beta);
end PilipchukIbrahim;
