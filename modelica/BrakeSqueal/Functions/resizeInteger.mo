within BrakeSqueal.Functions;
function resizeInteger "Integer x padded with zeros or cut to n entries (the caller asserts the size)"
  input Integer x[:] "Values";
  input Integer n "Wanted size";
  output Integer y[n] "Values, n entries";
algorithm
  for i in 1:n loop
    y[i] := if i <= size(x, 1) then x[i] else 0;
  end for;
end resizeInteger;
