within BrakeSqueal.Components;
model ModalDisc "Rotating modal disc in the stationary frame with E, F, J terms and mistuning masses (eqs. 2.5-2.8, C.5-C.7)"
  extends BrakeSqueal.Interfaces.PartialModalBody;
  import SI = BrakeSqueal.Units.SI;
  parameter Integer nodal_diameters[:] "Nodal diameters n of each mode";
  parameter Integer nodal_circles[:] "Nodal circles m of each mode";
  parameter Integer kind[:] "Kind of each mode: +1 cosine, -1 sine, 0 axisymmetric";
  parameter BrakeSqueal.Units.ModeShape normal_profile[:, :] "Radial profile W(r) of each mode at the connector points [point, mode]";
  parameter BrakeSqueal.Units.ModeShape tangential_profile[:, :] = zeros(size(normal_profile, 1), size(normal_profile, 2))
    "Radial profile T(r) of the tangential surface motion at the connector points [point, mode] (zeros: none, eq. 5.3)";
  parameter SI.Angle point_angle[:] = zeros(size(normal_profile, 1)) "Stationary-frame angle theta_S of each connector point (0: at the pin)";
  parameter SI.Mass mistuning_mass[:] = {0.0} "Mistuning point masses (Sec. 5.4.2); a 0 kg entry is an empty slot (rumoca 0.10.2 has no empty arrays, so a tuned disc has one)";
  parameter SI.Angle mistuning_angle[:] = zeros(size(mistuning_mass, 1)) "Angle of each mass from the pin at t = 0, anticlockwise";
  parameter BrakeSqueal.Units.ModeShape mistuning_profile[:, :] = zeros(size(mistuning_mass, 1), nModes)
    "Radial profile W(r_k) of each mode at the mass radius [mass, mode]";
  parameter Integer nPoints = size(normal_profile, 1) "Number of connector points (give it as a number: connector array sizes must evaluate without size())";
  final parameter Integer nMasses = size(mistuning_mass, 1) "Number of mistuning-mass slots";
  final parameter Boolean mistuned = max(mistuning_mass) > 0 "true if any slot holds a mass";
  final parameter Integer n[nModes] = BrakeSqueal.Functions.resizeInteger(nodal_diameters, nModes) "Nodal diameters, size-checked";
  final parameter Integer kind_checked[nModes] = BrakeSqueal.Functions.resizeInteger(kind, nModes) "Kinds, size-checked";
  final parameter Real G[nModes, nModes] = BrakeSqueal.Functions.pairMatrix(n,
    BrakeSqueal.Functions.resizeInteger(nodal_circles, nModes), kind_checked) "Pairing matrix of the rotation terms (E = 2 Omega G)";
  final parameter BrakeSqueal.Units.ModeShape normal_profile_checked[nPoints, nModes] =
    BrakeSqueal.Functions.resizeMatrix(normal_profile, nPoints, nModes) "Normal profiles, size-checked";
  final parameter BrakeSqueal.Units.ModeShape tangential_profile_checked[nPoints, nModes] =
    BrakeSqueal.Functions.resizeMatrix(tangential_profile, nPoints, nModes) "Tangential profiles, size-checked";
  final parameter BrakeSqueal.Units.ModeShape normal_shape[nPoints, nModes] = BrakeSqueal.Functions.discShapes(
    normal_profile_checked, n, kind_checked, point_angle_checked, false) "Out-of-plane shapes phi_j at the points";
  final parameter BrakeSqueal.Units.ModeShape tangential_shape[nPoints, nModes] = BrakeSqueal.Functions.discShapes(
    tangential_profile_checked, n, kind_checked, point_angle_checked, true)
    "Tangential surface shapes at the points (T sin(n theta) for cosine modes, -T cos(n theta) for sine modes)";
  final parameter SI.Angle point_angle_checked[nPoints] = BrakeSqueal.Functions.resize(point_angle, nPoints) "Point angles, size-checked";
  final parameter SI.Angle mass_angle[nMasses] = BrakeSqueal.Functions.resize(mistuning_angle, nMasses) "Mass angles, size-checked";
  final parameter BrakeSqueal.Units.ModeShape mass_profile[nMasses, nModes] = BrakeSqueal.Functions.resizeMatrix(mistuning_profile, nMasses, nModes)
    "Mass profiles, size-checked";
  BrakeSqueal.Interfaces.DiscPoint point[nPoints] "Contact points on the pin-side surface";
  BrakeSqueal.Interfaces.RealInput speed(unit = "rad/s") "Disc speed Omega (anticlockwise > 0)";
  BrakeSqueal.Interfaces.RealInput acceleration(unit = "rad/s2") "Disc angular acceleration dOmega/dt";
  BrakeSqueal.Interfaces.RealInput angle(unit = "rad") "Disc rotation angle since t = 0 (positions the mistuning masses)";
  BrakeSqueal.Interfaces.RealOutput modal_velocity[nModes] "Modal velocities dq (for the vibrometer)";
  SI.Force point_f_n[nPoints] "Normal forces on the disc at the points";
  SI.Force point_f_t[nPoints] "Tangential forces on the disc at the points";
  BrakeSqueal.Units.ModeShape mass_phi[nMasses, nModes] "Out-of-plane shapes at the moving masses";
  BrakeSqueal.Units.ModeShape mass_dphi[nMasses, nModes] "theta-derivative of the shapes at the masses [kg^(-1/2)/rad]";
  SI.Acceleration mass_acceleration[nMasses] "Out-of-plane acceleration of each mass (moving with the disc)";
  BrakeSqueal.Units.ModalForce mass_force[nModes] "Generalised inertia forces of the masses (L, P, S of eqs. C.5-C.7)";
equation
  assert(size(nodal_diameters, 1) == nModes and size(nodal_circles, 1) == nModes, "modal_data.mode_n = "
    + String(size(nodal_diameters, 1)) + " is invalid: mode_n and mode_m need " + String(nModes) + " values");
  assert(size(kind, 1) == nModes, "modal_data.mode_kind = " + String(size(kind, 1)) + " is invalid: "
    + String(nModes) + " values from ('c', 's', '0', '-')");
  assert(size(normal_profile, 1) == nPoints and size(normal_profile, 2) == nModes and size(tangential_profile, 1) == nPoints and size(tangential_profile, 2) == nModes
    and size(point_angle, 1) == nPoints, "disc.point_shapes = (" + String(size(normal_profile, 1)) + ", "
    + String(size(normal_profile, 2)) + ") is invalid: must have shape (" + String(nPoints) + ", " + String(nModes) + ")");
  assert(size(mistuning_angle, 1) == nMasses and size(mistuning_profile, 1) == nMasses and size(mistuning_profile, 2) == nModes,
    "disc.mistuning = " + String(size(mistuning_profile, 1)) + " is invalid: needs " + String(nMasses)
    + " masses with one angle and " + String(nModes) + " profile values each");
  for j in 1:nModes loop
    assert(kind_checked[j] <> 1 or n[j] == 0 or sum(abs(G[j, :])) > 0, "disc.modes = '(" + String(n[j]) + ","
      + String(nodal_circles[j]) + ")c' is invalid: a cosine mode needs its sine partner (same n, m) for rotation");
  end for;
  for k in 1:nMasses loop
    assert(mistuning_mass[k] >= 0, "disc.mistuning.mass = " + String(mistuning_mass[k]) + " is invalid: must be > 0 kg");
  end for;
  for h in 1:nPoints loop
    point_f_n[h] = point[h].f_n;
    point_f_t[h] = point[h].f_t;
    point[h].w = normal_shape[h, :]*q;
    point[h].v = tangential_shape[h, :]*q;
  end for;
  Q = transpose(normal_shape)*point_f_n + transpose(tangential_shape)*point_f_t;
  if mistuned then
  for k in 1:nMasses loop
    for j in 1:nModes loop
      mass_phi[k, j] = mass_profile[k, j]*BrakeSqueal.Functions.angular(n[j], kind_checked[j], mass_angle[k] + angle);
      mass_dphi[k, j] = mass_profile[k, j]*BrakeSqueal.Functions.angularDerivative(n[j], kind_checked[j], mass_angle[k] + angle);
    end for;
    mass_acceleration[k] = mass_phi[k, :]*ddq + 2*speed*(mass_dphi[k, :]*dq)
      + (acceleration*mass_dphi[k, :] - speed^2*(n .^ 2 .* mass_phi[k, :]))*q;
  end for;
  for j in 1:nModes loop
    mass_force[j] = -sum(mistuning_mass[k]*mass_phi[k, j]*mass_acceleration[k] for k in 1:nMasses);
  end for;
  else
  for k in 1:nMasses loop
    for j in 1:nModes loop
      mass_phi[k, j] = 0;
      mass_dphi[k, j] = 0;
    end for;
    mass_acceleration[k] = 0;
  end for;
  for j in 1:nModes loop
    mass_force[j] = 0;
  end for;
  end if;
  ddq = -2*speed*(G*dq) - 2*zeta_checked .* omega .* dq - (omega .^ 2 - speed^2*n .^ 2) .* q
    - acceleration*(G*q) - speed*(2*zeta_checked .* omega) .* (G*q) + Q + mass_force;
  modal_velocity = dq;
  annotation (Documentation(info = "<html>
<p>M(t) q'' + C(t) q' + K(t) q = Phi<sub>n</sub><sup>T</sup> f<sub>n</sub> + Phi<sub>t</sub><sup>T</sup> f<sub>t</sub> with</p>
<ul>
<li>M = I + sum<sub>k</sub> m<sub>k</sub> phi<sub>k</sub> phi<sub>k</sub><sup>T</sup> (I + L, eq. C.5),</li>
<li>C = 2 Omega G + D + sum<sub>k</sub> m<sub>k</sub> phi<sub>k</sub> (2 Omega dphi<sub>k</sub>)<sup>T</sup> (E + P, eqs. 2.6, C.6),</li>
<li>K = diag(omega<sup>2</sup>) - Omega<sup>2</sup> diag(n<sup>2</sup>) + Omega' G + Omega D G
 + sum<sub>k</sub> m<sub>k</sub> phi<sub>k</sub> (Omega<sup>2</sup> d2phi<sub>k</sub> + Omega' dphi<sub>k</sub>)<sup>T</sup> (F + J + S, eqs. 2.7-2.8, C.7),</li>
</ul>
<p>D = diag(2 zeta omega) acts in the rotating frame. The mass terms are written as the
inertia force -m<sub>k</sub> w<sub>k</sub>'' of each point mass moving with the disc
(its out-of-plane acceleration includes the convective terms), which expands to L, P, S.
Shapes: cosine mode W(r) cos(n theta), sine mode W(r) sin(n theta), axisymmetric W(r).</p></html>"));
end ModalDisc;
