within BrakeSqueal.Components;
model LineContact "Line contact of N_c spring-damper nodes along a disc radius with inclination and friction (eqs. 4.7-4.17, 5.3-5.4)"
  import SI = BrakeSqueal.Units.SI;
  import NonSI = BrakeSqueal.Units.NonSI;
  // schema:contact
  parameter Integer nodes = 13 "Contact nodes N_c across the pin face (Sec. 4.3)";
  parameter BrakeSqueal.Units.SI.Length radius = 0.12 "Radius of the middle of the contact line (calibrated, docs/model.md 'Calibration'; the thesis states no value)";
  parameter BrakeSqueal.Units.StiffnessPerLength normal_stiffness_per_length = 2900000000 "Normal contact stiffness k_n per length (Sec. 5.4.1)";
  parameter BrakeSqueal.Units.StiffnessPerLength tangential_stiffness_per_length = 0 "Tangential contact stiffness k_t per length (eq. 5.3 has none)";
  parameter BrakeSqueal.Units.DampingPerLength normal_damping_per_length = 19000 "Normal contact damping c_n per length (Sec. 5.4.1)";
  parameter BrakeSqueal.Units.DampingPerLength tangential_damping_per_length = 0 "Tangential contact damping c_t per length";
  parameter BrakeSqueal.Units.NonSI.Angle_deg inclination_deg = 8 "Pin inclination alpha, > 0 leaning, < 0 digging (Sec. 5.4)";
  parameter BrakeSqueal.Units.SI.Velocity min_reference_speed = 0.0001 "Floor of the reference speed V0 = max(|Omega| r, .) (Sec. 5.2.2: undefined at rest)";
  parameter Boolean unilateral = true "A node carries no tension: where k_n delta + c_n delta' would pull, or the node has left the disc (delta <= 0), its forces are zero, so the pin separates and lands again; `false`: the bilateral springs of eq. (5.3) (no limit-cycle amplitude is then reported after a loss of contact)";
  parameter BrakeSqueal.Units.SI.Length damping_onset = 1e-08 "Unilateral contact: the damper engages over the first `damping_onset` of compression, c_n min(1, delta / damping_onset), so that a landing node starts from zero force (continuous law; 0.4 % of the default static compression)";
  // /schema
  parameter SI.Length face_length "Length of the pin face along the disc radius (pin.depth)";
  parameter SI.Radius inner_radius "Inner radius of the disc (the nodes must lie on the disc)";
  parameter SI.Radius outer_radius "Outer radius of the disc";
  replaceable model FrictionLaw = BrakeSqueal.Components.FrictionLaws.Thesis
    constrainedby BrakeSqueal.Interfaces.PartialFrictionLaw "Friction law mu(V) of every node";
  FrictionLaw friction[nodes] "Friction law at each node";
  final parameter SI.Angle alpha = inclination_deg*0.017453292519943295 "Inclination [rad]";
  final parameter SI.Length node_offset[nodes] = BrakeSqueal.Functions.nodeOffsets(nodes, face_length) "Node positions across the pin face";
  final parameter SI.Length length_share[nodes] = BrakeSqueal.Functions.lengthShares(nodes, face_length) "Length share of each node";
  final parameter SI.Radius node_radius[nodes] = fill(radius, nodes) + node_offset "Disc radius of each node";
  final parameter SI.TranslationalSpringConstant kn[nodes] = normal_stiffness_per_length*length_share "Normal stiffness per node";
  final parameter SI.TranslationalDampingConstant cn[nodes] = normal_damping_per_length*length_share "Normal damping per node";
  final parameter SI.TranslationalSpringConstant kt[nodes] = tangential_stiffness_per_length*length_share "Tangential stiffness per node";
  final parameter SI.TranslationalDampingConstant ct[nodes] = tangential_damping_per_length*length_share "Tangential damping per node";
  BrakeSqueal.Interfaces.DiscPoint disc[nodes] "Disc side of each node";
  BrakeSqueal.Interfaces.PinPoint pin[nodes] "Pin side of each node";
  BrakeSqueal.Interfaces.RealInput speed(unit = "rad/s") "Disc speed Omega";
  SI.Length compression[nodes] "Compression delta = w_d + u_x cos(alpha) - u_y sin(alpha) (eq. 4.10)";
  SI.Velocity compression_rate[nodes] "d delta / dt";
  SI.Length slip[nodes] "Slip s = v_d - (u_x sin(alpha) + u_y cos(alpha))";
  SI.Velocity slip_rate[nodes] "ds / dt";
  SI.Force spring_damper_force[nodes] "k_n delta + c_n w delta' (w: damper onset)";
  SI.Force law_force[nodes] "k_n delta + c_n delta' (negative: tension, or out of contact)";
  SI.Force normal_force[nodes] "Normal force P (eq. 4.7; zero out of contact)";
  SI.Force tangential_force[nodes] "Tangential spring-damper force T (eq. 4.8)";
  SI.Force friction_force[nodes] "Friction force mu P";
  SI.Velocity relative_velocity[nodes] "V_rel = Omega r + s' (eq. 5.4)";
  SI.Velocity reference_speed[nodes] "V0 = max(|Omega| r, min_reference_speed)";
  SI.PerUnit friction_coefficient[nodes] "mu(V)";
  SI.PerUnit in_contact[nodes] "1 where the node carries force, else 0";
  SI.Force total_normal_force "Sum of the normal forces";
  SI.Force total_friction_force "Sum of the friction forces";
protected
  final parameter Real ca = cos(alpha) "cos(alpha)";
  final parameter Real sa = sin(alpha) "sin(alpha)";
  SI.PerUnit onset[nodes] "Damper share min(1, delta / damping_onset) (1: bilateral)";
equation
  // schema-asserts:contact
  assert(nodes >= 1 and nodes <= 1000, "contact.nodes = " + String(nodes) + " is invalid: must lie in [1, 1000]");
  assert(radius > 0, "contact.radius = " + String(radius) + " is invalid: must be > 0 m");
  assert(normal_stiffness_per_length >= 0, "contact.normal_stiffness_per_length = " + String(normal_stiffness_per_length) + " is invalid: must be >= 0 N/m^2");
  assert(normal_stiffness_per_length < 0 or (normal_stiffness_per_length >= 0 and normal_stiffness_per_length <= 1000000000000000.0), "contact.normal_stiffness_per_length = " + String(normal_stiffness_per_length) + " is invalid: must lie in [0, 1e+15] N/m^2");
  assert(tangential_stiffness_per_length >= 0, "contact.tangential_stiffness_per_length = " + String(tangential_stiffness_per_length) + " is invalid: must be >= 0 N/m^2");
  assert(tangential_stiffness_per_length < 0 or (tangential_stiffness_per_length >= 0 and tangential_stiffness_per_length <= 1000000000000000.0), "contact.tangential_stiffness_per_length = " + String(tangential_stiffness_per_length) + " is invalid: must lie in [0, 1e+15] N/m^2");
  assert(normal_damping_per_length >= 0, "contact.normal_damping_per_length = " + String(normal_damping_per_length) + " is invalid: must be >= 0 N s/m^2");
  assert(normal_damping_per_length < 0 or (normal_damping_per_length >= 0 and normal_damping_per_length <= 1000000000), "contact.normal_damping_per_length = " + String(normal_damping_per_length) + " is invalid: must lie in [0, 1e+09] N s/m^2");
  assert(tangential_damping_per_length >= 0, "contact.tangential_damping_per_length = " + String(tangential_damping_per_length) + " is invalid: must be >= 0 N s/m^2");
  assert(tangential_damping_per_length < 0 or (tangential_damping_per_length >= 0 and tangential_damping_per_length <= 1000000000), "contact.tangential_damping_per_length = " + String(tangential_damping_per_length) + " is invalid: must lie in [0, 1e+09] N s/m^2");
  assert(inclination_deg >= -89 and inclination_deg <= 89, "contact.inclination_deg = " + String(inclination_deg) + " is invalid: must lie in [-89, 89] deg");
  assert(min_reference_speed > 0, "contact.min_reference_speed = " + String(min_reference_speed) + " is invalid: must be > 0 m/s");
  assert(min_reference_speed <= 0 or (min_reference_speed >= 1e-12 and min_reference_speed <= 1000), "contact.min_reference_speed = " + String(min_reference_speed) + " is invalid: must lie in [1e-12, 1000] m/s");
  assert(damping_onset > 0, "contact.damping_onset = " + String(damping_onset) + " is invalid: must be > 0 m");
  assert(damping_onset <= 0 or (damping_onset >= 1e-15 and damping_onset <= 0.001), "contact.damping_onset = " + String(damping_onset) + " is invalid: must lie in [1e-15, 0.001] m");
  // /schema
  assert(node_radius[1] >= inner_radius and node_radius[nodes] <= outer_radius, "contact.radius = "
    + String(radius) + " is invalid: puts contact node(s) outside the disc [" + String(inner_radius)
    + ", " + String(outer_radius) + "] m (face length " + String(face_length) + " m)");
  for h in 1:nodes loop
    compression[h] = disc[h].w + pin[h].u_x*ca - pin[h].u_y*sa;
    compression_rate[h] = der(compression[h]);
    slip[h] = disc[h].v - (pin[h].u_x*sa + pin[h].u_y*ca);
    slip_rate[h] = der(slip[h]);
    onset[h] = if unilateral then noEvent(min(1.0, max(0.0, compression[h]/damping_onset))) else 1.0;
    spring_damper_force[h] = kn[h]*compression[h] + cn[h]*onset[h]*compression_rate[h];
    law_force[h] = kn[h]*compression[h] + cn[h]*compression_rate[h];
    in_contact[h] = if unilateral then noEvent(if compression[h] > 0 and spring_damper_force[h] > 0 then 1.0 else 0.0) else 1.0;
    normal_force[h] = in_contact[h]*spring_damper_force[h];
    tangential_force[h] = in_contact[h]*(kt[h]*slip[h] + ct[h]*slip_rate[h]);
    relative_velocity[h] = speed*node_radius[h] + slip_rate[h];
    reference_speed[h] = noEvent(max(abs(speed)*node_radius[h], min_reference_speed));
    friction[h].V = relative_velocity[h]/reference_speed[h];
    friction_coefficient[h] = friction[h].mu;
    friction_force[h] = friction_coefficient[h]*normal_force[h];
    // reactions on the contact = minus the forces on the bodies (Q = -Wn^T P - Vt^T (mu P + T))
    disc[h].f_n = normal_force[h];
    disc[h].f_t = friction_force[h] + tangential_force[h];
    pin[h].f_x = normal_force[h]*ca - (friction_force[h] + tangential_force[h])*sa;
    pin[h].f_y = -normal_force[h]*sa - (friction_force[h] + tangential_force[h])*ca;
  end for;
  total_normal_force = sum(normal_force);
  total_friction_force = sum(friction_force);
  annotation (Documentation(info = "<html>
<p>At node h (radius r<sub>h</sub>, theta = 0): compression delta = w<sub>d</sub> + w<sub>p</sub>,
w<sub>p</sub> = u<sub>x</sub> cos(alpha) - u<sub>y</sub> sin(alpha); slip s = v<sub>d</sub> - v<sub>p</sub>,
v<sub>p</sub> = u<sub>x</sub> sin(alpha) + u<sub>y</sub> cos(alpha) (eq. 4.10); P = k<sub>n</sub> delta
+ c<sub>n</sub> delta' (eq. 4.7), T = k<sub>t</sub> s + c<sub>t</sub> s' (eq. 4.8), friction mu(V) P with
V = (Omega r + s') / V0 (eq. 5.4). The force on the disc is (-P, -(mu P + T)); on the pin
(-P cos(alpha) + (mu P + T) sin(alpha), P sin(alpha) + (mu P + T) cos(alpha)), which reproduces
eqs. 4.12-4.17. Per-node values are per-length values times the node's length share
(trapezoidal rule). Unilateral contact: P = max(0, k<sub>n</sub> delta + c<sub>n</sub> w delta')
for delta &gt; 0 with w = min(1, delta / damping_onset), else 0.</p></html>"));
end LineContact;
