within BrakeSqueal.Components.FrictionLaws;
model Constant "mu = mu0 (Amontons, Ch. 4, the linear model eq. 4.18)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  // schema:constant
  parameter BrakeSqueal.Units.SI.PerUnit coefficient = 0.15 "Friction coefficient mu0";
  // /schema
equation
  // schema-asserts:constant
  assert(coefficient >= 0, "contact.friction.coefficient = " + String(coefficient) + " is invalid: must be >= 0");
  assert(coefficient < 0 or (coefficient >= 0 and coefficient <= 10), "contact.friction.coefficient = " + String(coefficient) + " is invalid: must lie in [0, 10]");
  // /schema
  mu = BrakeSqueal.Functions.constantFriction(V, coefficient);
end Constant;
