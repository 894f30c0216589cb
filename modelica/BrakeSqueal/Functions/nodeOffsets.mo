within BrakeSqueal.Functions;
function nodeOffsets "Positions zeta_h of the contact nodes across the pin face, centred and equally spaced"
  input Integer nodes "Number of contact nodes N_c";
  input Real face_length "Length of the pin face along the disc radius [m]";
  output Real offset[nodes] "Node positions [m]";
algorithm
  for h in 1:nodes loop
    offset[h] := if nodes == 1 then 0.0 else -0.5*face_length + (h - 1)*face_length/(nodes - 1);
  end for;
end nodeOffsets;
