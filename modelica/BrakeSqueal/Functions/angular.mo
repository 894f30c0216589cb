within BrakeSqueal.Functions;
function angular "Angular function of a disc mode: cos(n theta) (cosine), sin(n theta) (sine), 1 (axisymmetric), eq. 2.4"
  input Integer n "Nodal diameters";
  input Integer kind "+1 cosine, -1 sine, 0 axisymmetric";
  input Real theta "Stationary-frame angle from the pin [rad]";
  output Real c "Angular function [1]";
algorithm
  c := if kind == 1 then cos(n*theta) elseif kind == -1 then sin(n*theta) else 1.0;
end angular;
