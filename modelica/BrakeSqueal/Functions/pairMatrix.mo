within BrakeSqueal.Functions;
function pairMatrix "Skew matrix G of the rotation terms: G[c, s] = n, G[s, c] = -n for each (n, m) pair (E = 2 Omega G, eq. 2.6)"
  input Integer n[:] "Nodal diameters of each mode";
  input Integer m[size(n, 1)] "Nodal circles of each mode";
  input Integer kind[size(n, 1)] "+1 cosine, -1 sine, 0 axisymmetric";
  output Real G[size(n, 1), size(n, 1)] "Pairing matrix [1]";
algorithm
  for i in 1:size(n, 1) loop
    for j in 1:size(n, 1) loop
      G[i, j] := if n[i] > 0 and n[j] == n[i] and m[j] == m[i] and kind[i] == 1 and kind[j] == -1 then n[i]
        elseif n[i] > 0 and n[j] == n[i] and m[j] == m[i] and kind[i] == -1 and kind[j] == 1 then -n[i] else 0.0;
    end for;
  end for;
end pairMatrix;
