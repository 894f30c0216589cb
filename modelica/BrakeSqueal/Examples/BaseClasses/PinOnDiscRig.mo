within BrakeSqueal.Examples.BaseClasses;
partial model PinOnDiscRig "Pin-on-disc system of eq. (5.3): rotating disc, pin, line contact, static load, drive, vibrometer; outputs named as the Python result channels"
  import SI = BrakeSqueal.Units.SI;
  parameter BrakeSqueal.Records.PinOnDiscData data "Scenario data";
  parameter Integer nodes = 13 "Number of contact nodes (a number equal to data.nodes: connector array sizes must evaluate without the record)";
  parameter BrakeSqueal.Types.InitialState initial_state = BrakeSqueal.Types.InitialState.rest "Initialisation";
  parameter BrakeSqueal.Units.ModalDisplacement disc_q_start[disc.nModes] = zeros(disc.nModes) "Disc modal coordinates at t = 0 (initial_state = given)";
  parameter BrakeSqueal.Units.ModalVelocity disc_dq_start[disc.nModes] = zeros(disc.nModes) "Disc modal velocities at t = 0 (given)";
  parameter BrakeSqueal.Units.ModalDisplacement pin_q_start[pin.nModes] = zeros(pin.nModes) "Pin modal coordinates at t = 0 (given)";
  parameter BrakeSqueal.Units.ModalVelocity pin_dq_start[pin.nModes] = zeros(pin.nModes) "Pin modal velocities at t = 0 (given)";
  replaceable model FrictionLaw = BrakeSqueal.Components.FrictionLaws.Thesis
    constrainedby BrakeSqueal.Interfaces.PartialFrictionLaw "Friction law of the contact (redeclare with a class name: rumoca 0.10.2 drops modifiers on a redeclared class)";
  replaceable model Drive = BrakeSqueal.Sources.ConstantSpeed
    constrainedby BrakeSqueal.Interfaces.PartialDrive "Rig drive (the exported examples redeclare it with their speed)";
  Drive drive(start_from_rest = initial_state == BrakeSqueal.Types.InitialState.rest) "Rig drive";
  BrakeSqueal.Components.ModalDisc disc(nPoints = nodes, omega = data.disc_omega, zeta = data.disc_zeta,
    nodal_diameters = data.disc_nodal_diameters, nodal_circles = data.disc_nodal_circles, kind = data.disc_kind,
    normal_profile = data.disc_normal_profile, tangential_profile = data.disc_tangential_profile,
    mistuning_mass = data.mistuning_mass, mistuning_angle = data.mistuning_angle,
    mistuning_profile = data.disc_mistuning_profile) "Rotating modal disc";
  BrakeSqueal.Components.ModalPin pin(nPoints = nodes, omega = data.pin_omega, zeta = data.pin_zeta, shape_x = data.pin_shape_x,
    shape_y = data.pin_shape_y, load_shape = data.pin_load_shape) "Modal pin";
  BrakeSqueal.Components.LineContact contact(nodes = nodes, face_length = data.pin_depth, radius = data.radius,
    inner_radius = data.inner_radius, outer_radius = data.outer_radius,
    normal_stiffness_per_length = data.normal_stiffness_per_length,
    tangential_stiffness_per_length = data.tangential_stiffness_per_length,
    normal_damping_per_length = data.normal_damping_per_length,
    tangential_damping_per_length = data.tangential_damping_per_length, inclination_deg = data.inclination_deg,
    min_reference_speed = data.min_reference_speed, unilateral = data.unilateral,
    damping_onset = data.damping_onset, redeclare model FrictionLaw = FrictionLaw) "Line contact";
  BrakeSqueal.Sources.StaticLoad load(static_load = data.static_load) "Static load on the pin";
  BrakeSqueal.Sensors.LaserVibrometer ldv(nodal_diameters = data.disc_nodal_diameters, kind = data.disc_kind,
    profile = data.ldv_profile, radius = data.ldv_radius, scan_speed = data.ldv_scan_speed) "Circular-scanning vibrometer";
  final parameter Integer centre = div(nodes, 2) + 1 "Index of the contact centre node";
  final parameter BrakeSqueal.Units.ModeShape pin_tangential_row[pin.nModes] = pin.phi_x[centre, :]*sin(contact.alpha)
    + pin.phi_y[centre, :]*cos(contact.alpha) "Pin tip motion in the sliding direction per unit q_p (centre node)";
  SI.Position disc_normal_displacement "Disc out-of-plane displacement at the contact centre, towards the pin";
  SI.Velocity disc_normal_velocity "Disc out-of-plane velocity at the contact centre";
  SI.Position pin_tangential_displacement "Pin tip displacement in the sliding direction (contact centre)";
  SI.Velocity pin_tangential_velocity "Pin tip velocity in the sliding direction (contact centre)";
  SI.Velocity disc_surface_speed "Disc surface speed Omega r at the contact centre";
  SI.Velocity relative_velocity "Sliding velocity of the disc relative to the pin at the contact centre";
  SI.PerUnit friction_coefficient "Friction coefficient at the contact centre";
  SI.Force normal_force "Total normal contact force (sum over nodes)";
  SI.Force friction_force "Total friction force on the pin (sum over nodes)";
  SI.Force min_node_normal_force "Smallest nodal normal force of the spring-damper law (negative: tension, or a node out of contact)";
  SI.PerUnit nodes_in_contact "Number of contact nodes carrying force";
  SI.Velocity ldv_velocity "Velocity seen by the vibrometer";
initial equation
  if initial_state == BrakeSqueal.Types.InitialState.rest then
    disc.dq = zeros(disc.nModes);
    disc.ddq = zeros(disc.nModes);
    pin.dq = zeros(pin.nModes);
    pin.ddq = zeros(pin.nModes);
  else
    disc.q = disc_q_start;
    disc.dq = disc_dq_start;
    pin.q = pin_q_start;
    pin.dq = pin_dq_start;
  end if;
equation
  assert(data.nodes == nodes and size(data.disc_normal_profile, 1) == nodes and size(data.pin_shape_x, 1) == nodes,
    "contact.nodes = " + String(nodes) + " is invalid: the disc and pin data hold "
    + String(size(data.disc_normal_profile, 1)) + " and " + String(size(data.pin_shape_x, 1)) + " contact points");
  connect(disc.point, contact.disc);
  connect(pin.point, contact.pin);
  connect(load.flange, pin.load);
  connect(drive.speed, disc.speed);
  connect(drive.acceleration, disc.acceleration);
  connect(drive.angle, disc.angle);
  connect(drive.speed, contact.speed);
  connect(disc.modal_velocity, ldv.modal_velocity);
  disc_normal_displacement = disc.normal_shape[centre, :]*disc.q;
  disc_normal_velocity = disc.normal_shape[centre, :]*disc.dq;
  pin_tangential_displacement = pin_tangential_row*pin.q;
  pin_tangential_velocity = pin_tangential_row*pin.dq;
  disc_surface_speed = drive.speed*contact.node_radius[centre];
  relative_velocity = contact.relative_velocity[centre];
  friction_coefficient = contact.friction_coefficient[centre];
  normal_force = contact.total_normal_force;
  friction_force = contact.total_friction_force;
  min_node_normal_force = min(contact.law_force);
  nodes_in_contact = sum(contact.in_contact);
  ldv_velocity = ldv.velocity;
  annotation (Documentation(info = "<html><p>Extend with a data record
(<code>data = MyScenario.Data()</code>), redeclare <code>FrictionLaw</code> and <code>Drive</code>
with classes that carry their parameters (as <code>brakesqueal export-modelica</code> writes them). <code>initial_state = rest</code>: the
static equilibrium under the load with the disc at rest and no friction (the drive outputs
Omega = 0 during initialisation, so V<sub>rel</sub> = 0 and mu(0) = 0 for the odd laws);
the disc runs at speed from t = 0 (thesis Sec. 5.4.1).</p></html>"));
end PinOnDiscRig;
