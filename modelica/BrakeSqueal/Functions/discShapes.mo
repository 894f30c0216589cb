within BrakeSqueal.Functions;
function discShapes "Disc mode shapes at points from their radial profiles: W cos(n theta), W sin(n theta), W (or the tangential T sin, -T cos, T)"
  input Real profile[:, :] "Radial profile at each point [point, mode] [kg^(-1/2)]";
  input Integer n[size(profile, 2)] "Nodal diameters";
  input Integer kind[size(profile, 2)] "+1 cosine, -1 sine, 0 axisymmetric";
  input Real theta[size(profile, 1)] "Angle of each point [rad]";
  input Boolean tangential "false: out-of-plane shapes; true: tangential surface shapes";
  output Real shape[size(profile, 1), size(profile, 2)] "Shapes [kg^(-1/2)]";
algorithm
  for h in 1:size(profile, 1) loop
    for j in 1:size(profile, 2) loop
      if not tangential then
        shape[h, j] := profile[h, j]*angular(n[j], kind[j], theta[h]);
      elseif kind[j] == 1 then
        shape[h, j] := profile[h, j]*sin(n[j]*theta[h]);
      elseif kind[j] == -1 then
        shape[h, j] := -profile[h, j]*cos(n[j]*theta[h]);
      else
        shape[h, j] := profile[h, j];
      end if;
    end for;
  end for;
end discShapes;
