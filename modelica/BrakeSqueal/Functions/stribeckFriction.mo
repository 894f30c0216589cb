within BrakeSqueal.Functions;
function stribeckFriction "Eq. (1.5): mu = [mu_d + (mu_s - mu_d) exp(-(|V|/v_s)^delta)] tanh(V/eps) + mu_v V"
  input Real V "Normalised relative velocity [1]";
  input Real static_coefficient "Static friction coefficient mu_s [1]";
  input Real dynamic_coefficient "Dynamic friction coefficient mu_d [1]";
  input Real stribeck_velocity "Stribeck velocity v_s (normalised) [1]";
  input Real exponent "Stribeck exponent delta [1]";
  input Real viscous_coefficient "Viscous coefficient mu_v [1]";
  input Real smoothing "Smoothing width of sgn(V) [1]";
  output Real mu "Friction coefficient [1]";
algorithm
  mu := (dynamic_coefficient + (static_coefficient - dynamic_coefficient)
    *exp(-(abs(V)/stribeck_velocity)^exponent))*tanh(V/smoothing) + viscous_coefficient*V;
end stribeckFriction;
