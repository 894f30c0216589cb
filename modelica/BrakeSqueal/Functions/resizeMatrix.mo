within BrakeSqueal.Functions;
function resizeMatrix "Matrix x padded with zeros or cut to n1 x n2 (the caller asserts the size)"
  input Real x[:, :] "Values";
  input Integer n1 "Wanted rows";
  input Integer n2 "Wanted columns";
  output Real y[n1, n2] "Values, n1 x n2";
algorithm
  for i in 1:n1 loop
    for j in 1:n2 loop
      y[i, j] := if i <= size(x, 1) and j <= size(x, 2) then x[i, j] else 0.0;
    end for;
  end for;
end resizeMatrix;
