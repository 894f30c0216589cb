within BrakeSqueal.Examples.Fig5_10Mistuned40g;
model Nonlinear "Nonlinear pin-on-disc model (eq. 5.3) of scenario fig5_10_mistuned_40g"
  extends BrakeSqueal.Examples.BaseClasses.PinOnDiscRig(
    data = BrakeSqueal.Examples.Fig5_10Mistuned40g.Data(),
    nodes = 13,
    initial_state = BrakeSqueal.Types.InitialState.given,
    disc_q_start = {-2.667212309040033e-06, 0.0, -1.1512247460166718e-06, -8.744502535818509e-07, 0.0, -1.6695174755363826e-07,
      0.0, -5.2259343275148705e-08, 0.0, 1.639106245439843e-09, 2.3777569755202053e-09, 0.0,
      -2.129885447330295e-08, 0.0, 3.702915031117136e-09, 0.0, -1.0176963039936795e-08, 0.0,
      3.5201656744524413e-09, 0.0, -5.411095778705328e-09, 0.0, 2.6193578565549564e-09, 2.7134529055402643e-09,
      0.0, 3.4541983797156303e-09, 0.0, -3.1070471083731716e-09, 0.0, 2.687443550700107e-09,
      0.0},
    disc_dq_start = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0},
    pin_q_start = {1.621015355405937e-05, -1.2491482930164476e-07, 5.168858955337399e-06, -6.964302164259605e-09, -7.040404678841551e-08, 9.2139006756782e-10,
      -1.4890972559385202e-09, -3.212101166127032e-08, -9.543958383649174e-08, -6.580387711827501e-10, -1.4895679894462503e-08, 1.0237667684996749e-10,
      -3.176060778204079e-10},
    pin_dq_start = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
      0.0},
    redeclare model FrictionLaw = BrakeSqueal.Examples.Fig5_10Mistuned40g.Friction,
    redeclare model Drive = BrakeSqueal.Examples.Fig5_10Mistuned40g.RigDrive);
  annotation (experiment(StartTime = 0, StopTime = 2.6, Interval = 5e-05, Tolerance = 1e-08));
end Nonlinear;
