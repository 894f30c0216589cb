within BrakeSqueal.Interfaces;
connector PinPoint "Point on the pin's tip face: motion in the pin frame (x along the pin towards the disc, y sliding), forces on the pin"
  BrakeSqueal.Units.SI.Position u_x "Displacement along the pin axis, towards the disc (Python pin.u_x)";
  BrakeSqueal.Units.SI.Position u_y "Displacement in the sliding direction (Python pin.u_y)";
  flow BrakeSqueal.Units.SI.Force f_x "Force on the pin along x, positive into the component (Python pin.f_x)";
  flow BrakeSqueal.Units.SI.Force f_y "Force on the pin along y, positive into the component (Python pin.f_y)";
  annotation (Documentation(info = "<html><p>Balanced: two potential and two flow variables,
in the pin's own frame (eq. 4.10).</p></html>"));
end PinPoint;
