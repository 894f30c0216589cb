within BrakeSqueal.Functions;
function angularDerivative "d/dtheta of the angular function of a disc mode"
  input Integer n "Nodal diameters";
  input Integer kind "+1 cosine, -1 sine, 0 axisymmetric";
  input Real theta "Stationary-frame angle from the pin [rad]";
  output Real dc "Derivative of the angular function [1/rad]";
algorithm
  dc := if kind == 1 then -n*sin(n*theta) elseif kind == -1 then n*cos(n*theta) else 0.0;
end angularDerivative;
