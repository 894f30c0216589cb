within BrakeSqueal.Sensors;
model LaserVibrometer "LDV: out-of-plane velocity of the disc at a fixed or circularly scanning beam (Secs. 2.3.4, 5.4.1, eq. 2.16)"
  import SI = BrakeSqueal.Units.SI;
  parameter Integer nodal_diameters[:] "Nodal diameters n of the disc modes";
  parameter Integer kind[:] "Kind of each disc mode: +1 cosine, -1 sine, 0 axisymmetric";
  parameter BrakeSqueal.Units.ModeShape profile[:] "Radial profile W(r_b) of each disc mode at the beam radius";
  parameter SI.Radius radius "Beam radius r_b (the profile is evaluated there)";
  parameter SI.AngularVelocity scan_speed = 0 "Observer speed Omega_b of a circular scan (0: fixed beam; + with the disc)";
  parameter SI.Angle start_angle = 0 "Beam angle theta_0 at t = 0 (from the pin, anticlockwise)";
  final parameter Integer nModes = size(profile, 1) "Number of disc modes";
  BrakeSqueal.Interfaces.RealInput modal_velocity[nModes] "Modal velocities of the disc";
  BrakeSqueal.Interfaces.RealOutput velocity(unit = "m/s") "Measured out-of-plane velocity (towards the pin side)";
  SI.Angle beam_angle "Beam angle theta_b(t) = theta_0 + Omega_b t";
  BrakeSqueal.Units.ModeShape beam_shape[nModes] "Out-of-plane shapes at the beam point";
equation
  assert(size(nodal_diameters, 1) == nModes and size(kind, 1) == nModes, "ldv.profile = " + String(nModes)
    + " is invalid: needs one value per disc mode (" + String(size(kind, 1)) + ")");
  assert(radius > 0, "ldv.radius = " + String(radius) + " is invalid: must be > 0 m");
  beam_angle = start_angle + scan_speed*time;
  for j in 1:nModes loop
    beam_shape[j] = profile[j]*BrakeSqueal.Functions.angular(nodal_diameters[j], kind[j], beam_angle);
  end for;
  velocity = beam_shape*modal_velocity;
  annotation (Documentation(info = "<html><p>v(t) = phi(r<sub>b</sub>, theta<sub>b</sub>(t)) . q'(t):
the stationary-frame field under the beam (as <code>brakesqueal.components.ldv</code>; the
convective term of the material point is not included). No noise.</p></html>"));
end LaserVibrometer;
