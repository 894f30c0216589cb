within BrakeSqueal.Functions;
function pilipchukIbrahimFriction "Eq. (1.6): mu = [mu_d + (mu_s - mu_d) / cosh(alpha V)] tanh(beta V)"
  input Real V "Normalised relative velocity [1]";
  input Real static_coefficient "Static friction coefficient mu_s [1]";
  input Real dynamic_coefficient "Dynamic friction coefficient mu_d [1]";
  input Real alpha "Decay coefficient alpha [1]";
  input Real beta "Steepness beta of tanh [1]";
  output Real mu "Friction coefficient [1]";
algorithm
  mu := (dynamic_coefficient + (static_coefficient - dynamic_coefficient)*sech(alpha*V))*tanh(beta*V);
end pilipchukIbrahimFriction;
