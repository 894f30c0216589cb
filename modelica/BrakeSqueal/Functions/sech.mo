within BrakeSqueal.Functions;
function sech "1 / cosh(x) without overflow for large |x|"
  input Real x "Argument [1]";
  output Real y "Hyperbolic secant [1]";
protected
  Real e "exp(-|x|) [1]";
algorithm
  e := exp(-abs(x));
  y := 2*e/(1 + e*e);
end sech;
