within BrakeSqueal.Components.FrictionLaws;
model Constant "mu = mu0 (Amontons, Ch. 4, the linear model eq. 4.18)"
  extends BrakeSqueal.Interfaces.PartialFrictionLaw;
  parameter BrakeSqueal.Units.SI.PerUnit coefficient = 0.15 "Friction coefficient mu0";
equation
  assert(coefficient >= 0, "contact.friction.coefficient = " + String(coefficient) + " is invalid: must be >= 0");
  mu = BrakeSqueal.Functions.constantFriction(V, coefficient);
end Constant;
