within BrakeSqueal.Records;
record PinOnDiscData "Data of one pin-on-disc scenario: modal data at the contact points, contact, load, drive (written by brakesqueal export-modelica)"
  import SI = BrakeSqueal.Units.SI;
  import NonSI = BrakeSqueal.Units.NonSI;
  parameter String scenario = "" "Name of the scenario file the data come from";
  // disc
  parameter SI.AngularFrequency disc_omega[:] "Disc natural angular frequencies (Disc.omega)";
  parameter SI.PerUnit disc_zeta[:] "Disc modal damping ratios";
  parameter Integer disc_nodal_diameters[:] "Nodal diameters n of each disc mode";
  parameter Integer disc_nodal_circles[:] "Nodal circles m of each disc mode";
  parameter Integer disc_kind[:] "+1 cosine, -1 sine, 0 axisymmetric";
  parameter BrakeSqueal.Units.ModeShape disc_normal_profile[:, :] "W(r_h) at the contact nodes [node, mode]";
  parameter BrakeSqueal.Units.ModeShape disc_tangential_profile[:, :] "T(r_h) at the contact nodes [node, mode] (zeros without disc tangential coupling)";
  parameter SI.Radius inner_radius "Disc inner radius";
  parameter SI.Radius outer_radius "Disc outer radius";
  parameter SI.Mass mistuning_mass[:] "Mistuning masses";
  parameter SI.Angle mistuning_angle[:] "Angle of each mass from the pin at t = 0";
  parameter BrakeSqueal.Units.ModeShape disc_mistuning_profile[:, :] "W(r_k) at the mass radii [mass, mode]";
  // pin
  parameter SI.AngularFrequency pin_omega[:] "Pin natural angular frequencies";
  parameter SI.PerUnit pin_zeta[:] "Pin modal damping ratios";
  parameter BrakeSqueal.Units.ModeShape pin_shape_x[:, :] "Pin x shapes at the contact points [node, mode]";
  parameter BrakeSqueal.Units.ModeShape pin_shape_y[:, :] "Pin y shapes at the contact points [node, mode]";
  parameter BrakeSqueal.Units.ModeShape pin_load_shape[:] "Pin x shape at the load point";
  parameter SI.Length pin_depth "Pin face length along the disc radius (contact line length)";
  // contact
  parameter Integer nodes "Number of contact nodes";
  parameter SI.Radius radius "Radius of the middle of the contact line";
  parameter BrakeSqueal.Units.StiffnessPerLength normal_stiffness_per_length "k_hat_n";
  parameter BrakeSqueal.Units.StiffnessPerLength tangential_stiffness_per_length "k_hat_t";
  parameter BrakeSqueal.Units.DampingPerLength normal_damping_per_length "c_hat_n";
  parameter BrakeSqueal.Units.DampingPerLength tangential_damping_per_length "c_hat_t";
  parameter NonSI.Angle_deg inclination_deg "Pin inclination alpha";
  parameter SI.Velocity min_reference_speed "Floor of the reference speed V0";
  parameter Boolean unilateral "A node carries no tension";
  parameter SI.Length damping_onset "Compression over which the damper engages (unilateral)";
  // load, drive, vibrometer
  parameter SI.Force static_load "Static load N";
  parameter NonSI.AngularVelocity_rpm speed_rpm "Disc speed of a constant-speed drive";
  parameter SI.Radius ldv_radius "Beam radius of the vibrometer";
  parameter BrakeSqueal.Units.ModeShape ldv_profile[:] "W(r_b) of each disc mode at the beam radius";
  parameter SI.AngularVelocity ldv_scan_speed "Observer speed of the circular scan";
end PinOnDiscData;
