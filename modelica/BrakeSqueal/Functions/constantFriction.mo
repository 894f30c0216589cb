within BrakeSqueal.Functions;
function constantFriction "mu = mu0 (Amontons, thesis Ch. 4; valid while V > 0)"
  input Real V "Normalised relative velocity [1]";
  input Real coefficient "Friction coefficient mu0 [1]";
  output Real mu "Friction coefficient [1]";
algorithm
  mu := coefficient;
end constantFriction;
