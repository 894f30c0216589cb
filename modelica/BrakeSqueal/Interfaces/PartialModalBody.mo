within BrakeSqueal.Interfaces;
partial model PartialModalBody "Body of mass-normalised modes with modal damping (eqs. 4.2, 4.5)"
  import SI = BrakeSqueal.Units.SI;
  parameter SI.AngularFrequency omega[:] "Undamped natural angular frequencies of the free modes";
  parameter SI.PerUnit zeta[:] = zeros(size(omega, 1)) "Modal damping ratios";
  final parameter Integer nModes = size(omega, 1) "Number of modes";
  final parameter SI.PerUnit zeta_checked[nModes] = BrakeSqueal.Functions.resize(zeta, nModes) "Damping ratios, size-checked";
  BrakeSqueal.Units.ModalDisplacement q[nModes] "Modal coordinates";
  BrakeSqueal.Units.ModalVelocity dq[nModes] "Modal velocities";
  BrakeSqueal.Units.ModalAcceleration ddq[nModes] "Modal accelerations";
  BrakeSqueal.Units.ModalForce Q[nModes] "Generalised forces from the connectors";
equation
  assert(size(zeta, 1) == nModes, "modal_data.damping_ratios = " + String(size(zeta, 1))
    + " is invalid: must be " + String(nModes) + " values in [0, 1)");
  for j in 1:nModes loop
    assert(omega[j] >= 0, "modal_data.frequencies_hz = " + String(omega[j]/6.283185307179586)
      + " is invalid: must be finite and >= 0 Hz");
    assert(zeta_checked[j] >= 0 and zeta_checked[j] < 1, "modal_data.damping_ratios = "
      + String(zeta_checked[j]) + " is invalid: must be " + String(nModes) + " values in [0, 1)");
  end for;
  der(q) = dq;
  der(dq) = ddq;
  annotation (Documentation(info = "<html><p>States <code>q</code>, <code>dq</code> of unit modal
masses. Extensions add the equation of motion for <code>ddq</code> and the connector
kinematics. A damping-ratio array of the wrong size is refused by an assert (the value
shown is its size).</p></html>"));
end PartialModalBody;
