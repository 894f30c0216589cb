within BrakeSqueal.Functions;
function resize "x padded with zeros or cut to n entries (the caller asserts size(x, 1) == n with its own message)"
  input Real x[:] "Values";
  input Integer n "Wanted size";
  output Real y[n] "Values, n entries";
algorithm
  for i in 1:n loop
    y[i] := if i <= size(x, 1) then x[i] else 0.0;
  end for;
end resize;
