within BrakeSqueal.Functions;
function thesisFriction "Eq. (5.5): mu = a1 V / (V^4 + alpha V^2 + beta) + (2 mu_d / pi) arctan(eta V)"
  input Real V "Normalised relative velocity [1]";
  input Real a1 "Coefficient a1 [1]";
  input Real alpha "Coefficient alpha [1]";
  input Real beta "Coefficient beta [1]";
  input Real eta "Coefficient eta [1]";
  input Real dynamic_coefficient "Dynamic friction coefficient mu_d [1]";
  output Real mu "Friction coefficient [1]";
algorithm
  mu := a1*V/(V^4 + alpha*V^2 + beta) + 2*dynamic_coefficient/3.14159265358979323846*atan(eta*V);
end thesisFriction;
