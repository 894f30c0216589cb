within BrakeSqueal.Functions;
function speedProfile "Speed, acceleration or rotation angle of a piecewise-linear speed profile (constant outside the points; the angle is the exact integral)"
  input Real times[:] "Times of the points, from 0, increasing [s]";
  input Real speeds[size(times, 1)] "Speeds at the points [rad/s]";
  input Real t "Time [s]";
  input Integer what "1: speed [rad/s], 2: acceleration [rad/s2], 3: angle since t = 0 [rad]";
  output Real y "The quantity asked for";
protected
  Integer np = size(times, 1) "Number of points";
  Real phi "Angle at the start of the current segment [rad]";
  Real a "Acceleration of the current segment [rad/s2]";
  Real dt "Time since the start of the current segment [s]";
  Boolean done "Segment found";
algorithm
  phi := 0;
  y := 0;
  done := false;
  if t <= times[1] then
    y := if what == 1 then speeds[1] elseif what == 2 then 0 else speeds[1]*t;
    done := true;
  end if;
  for k in 1:np - 1 loop
    a := (speeds[k + 1] - speeds[k])/(times[k + 1] - times[k]);
    if not done and t < times[k + 1] then
      dt := t - times[k];
      y := if what == 1 then speeds[k] + a*dt elseif what == 2 then a else phi + speeds[k]*dt + 0.5*a*dt*dt;
      done := true;
    end if;
    phi := phi + 0.5*(speeds[k] + speeds[k + 1])*(times[k + 1] - times[k]);
  end for;
  if not done then
    y := if what == 1 then speeds[np] elseif what == 2 then 0 else phi + speeds[np]*(t - times[np]);
  end if;
end speedProfile;
