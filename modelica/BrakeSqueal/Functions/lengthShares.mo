within BrakeSqueal.Functions;
function lengthShares "Length share of each contact node (trapezoidal rule: the ends get half; sums to the face length)"
  input Integer nodes "Number of contact nodes N_c";
  input Real face_length "Length of the pin face along the disc radius [m]";
  output Real share[nodes] "Length shares [m]";
algorithm
  for h in 1:nodes loop
    share[h] := if nodes == 1 then face_length elseif h == 1 or h == nodes
      then 0.5*face_length/(nodes - 1) else face_length/(nodes - 1);
  end for;
end lengthShares;
