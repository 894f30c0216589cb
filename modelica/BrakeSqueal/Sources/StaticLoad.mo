within BrakeSqueal.Sources;
model StaticLoad "Constant force N on the pin's load point, towards the disc (the rig's dead weight, Sec. 6.2.3)"
  parameter BrakeSqueal.Units.SI.Force static_load = 98.0 "Static load N (thesis Fig. 5.5: 98 N)";
  BrakeSqueal.Interfaces.Flange flange "Connect to the pin's load flange";
equation
  assert(static_load >= 0, "load.static_load = " + String(static_load) + " is invalid: must be >= 0 N");
  flange.f = -static_load;
end StaticLoad;
