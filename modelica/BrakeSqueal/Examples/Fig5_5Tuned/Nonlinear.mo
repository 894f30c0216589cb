within BrakeSqueal.Examples.Fig5_5Tuned;
model Nonlinear "Nonlinear pin-on-disc model (eq. 5.3) of scenario fig5_5_tuned"
  extends BrakeSqueal.Examples.BaseClasses.PinOnDiscRig(
    data = BrakeSqueal.Examples.Fig5_5Tuned.Data(),
    nodes = 13,
    initial_state = BrakeSqueal.Types.InitialState.given,
    disc_q_start = {-2.6672123090870527e-06, 0.0, -1.151224746036368e-06, -8.744502536008663e-07, 0.0, -1.6695174755825147e-07,
      0.0, -5.225934327688675e-08, 0.0, 1.6391062436259732e-09, 2.3777569733809744e-09, 0.0,
      -2.129885447412532e-08, 0.0, 3.7029150299309088e-09, 0.0, -1.0176963040382849e-08, 0.0,
      3.52016567385905e-09, 0.0, -5.411095778970462e-09, 0.0, 2.61935785635509e-09, 2.713452905215836e-09,
      0.0, 3.454198379463234e-09, 0.0, -3.1070471085414627e-09, 0.0, 2.6874435505357213e-09,
      0.0},
    disc_dq_start = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0},
    pin_q_start = {1.621233162013836e-05, -1.249148375398209e-07, 5.171381574938878e-06, -6.964302075633624e-09, -7.04018621479089e-08, 9.213900576440526e-10,
      -1.4890972389272386e-09, -3.212434070237274e-08, -9.543958384618158e-08, -6.58038763327209e-10, -1.4896932464511622e-08, 1.0237667573706305e-10,
      -3.1760607437453983e-10},
    pin_dq_start = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0},
    redeclare model FrictionLaw = BrakeSqueal.Examples.Fig5_5Tuned.Friction,
    redeclare model Drive = BrakeSqueal.Examples.Fig5_5Tuned.RigDrive);
  annotation (experiment(StartTime = 0, StopTime = 0.3, Interval = 1e-05, Tolerance = 1e-08));
end Nonlinear;
