within BrakeSqueal.Functions;
function smoothCoulombFriction "mu = mu_d tanh(V / eps): Coulomb's law smoothed over eps"
  input Real V "Normalised relative velocity [1]";
  input Real dynamic_coefficient "Dynamic friction coefficient mu_d [1]";
  input Real smoothing "Smoothing width eps [1]";
  output Real mu "Friction coefficient [1]";
algorithm
  mu := dynamic_coefficient*tanh(V/smoothing);
end smoothCoulombFriction;
