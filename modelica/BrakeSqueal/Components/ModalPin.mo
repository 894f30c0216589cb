within BrakeSqueal.Components;
model ModalPin "Modal pin in its own frame: q'' + D q' + Omega^2 q = Phi^T F (eqs. 4.5, 5.2)"
  extends BrakeSqueal.Interfaces.PartialModalBody;
  import SI = BrakeSqueal.Units.SI;
  parameter BrakeSqueal.Units.ModeShape shape_x[:, :] "x shapes (along the pin, towards the disc) at the contact points [point, mode]";
  parameter BrakeSqueal.Units.ModeShape shape_y[:, :] = zeros(size(shape_x, 1), size(shape_x, 2)) "y shapes (sliding direction) at the contact points [point, mode]";
  parameter BrakeSqueal.Units.ModeShape load_shape[:] = zeros(nModes) "x shape at the load point (chuck), where the static load acts";
  parameter Integer nPoints = size(shape_x, 1) "Number of contact points (give it as a number: connector array sizes must evaluate without size())";
  final parameter BrakeSqueal.Units.ModeShape phi_x[nPoints, nModes] = BrakeSqueal.Functions.resizeMatrix(shape_x, nPoints, nModes) "x shapes, size-checked";
  final parameter BrakeSqueal.Units.ModeShape phi_y[nPoints, nModes] = BrakeSqueal.Functions.resizeMatrix(shape_y, nPoints, nModes) "y shapes, size-checked";
  final parameter BrakeSqueal.Units.ModeShape phi_load[nModes] = BrakeSqueal.Functions.resize(load_shape, nModes) "Load-point shape, size-checked";
  BrakeSqueal.Interfaces.PinPoint point[nPoints] "Contact points on the tip face";
  BrakeSqueal.Interfaces.Flange load "Load point at the chuck (x direction)";
  SI.Force point_f_x[nPoints] "Forces on the pin along x at the points";
  SI.Force point_f_y[nPoints] "Forces on the pin along y at the points";
equation
  assert(size(shape_x, 1) == nPoints and size(shape_x, 2) == nModes and size(shape_y, 1) == nPoints and size(shape_y, 2) == nModes,
    "pin.point_shapes = (" + String(size(shape_x, 1)) + ", " + String(size(shape_x, 2))
    + ") is invalid: must have shape (" + String(nPoints) + ", " + String(nModes) + ")");
  assert(size(load_shape, 1) == nModes, "pin.load_shape = " + String(size(load_shape, 1))
    + " is invalid: must have " + String(nModes) + " values");
  for h in 1:nPoints loop
    point_f_x[h] = point[h].f_x;
    point_f_y[h] = point[h].f_y;
    point[h].u_x = phi_x[h, :]*q;
    point[h].u_y = phi_y[h, :]*q;
  end for;
  load.s = phi_load*q;
  Q = transpose(phi_x)*point_f_x + transpose(phi_y)*point_f_y + phi_load*load.f;
  ddq = -2*zeta_checked .* omega .* dq - omega .^ 2 .* q + Q;
  annotation (Documentation(info = "<html><p>Mass-normalised modes with modal damping; the
shapes at the contact points follow the contact location (corner or neutral axis, Fig. 4.22)
and are data (from the beam model or a UFF file).</p></html>"));
end ModalPin;
