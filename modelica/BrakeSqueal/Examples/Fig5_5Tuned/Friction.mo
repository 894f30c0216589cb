within BrakeSqueal.Examples.Fig5_5Tuned;
model Friction "Friction law of scenario fig5_5_tuned"
  extends BrakeSqueal.Components.FrictionLaws.Thesis(a1 = 0.023, alpha = 100.0, beta = 0.0001, eta = 1000.0, dynamic_coefficient = 0.15);
end Friction;
