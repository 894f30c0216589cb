within BrakeSqueal.Examples.Fig5_5Tuned;
model LinearFriction "Constant friction mu(V = 1) of the linear model"
  extends BrakeSqueal.Components.FrictionLaws.Constant(coefficient = 0.1501322296127852);
end LinearFriction;
