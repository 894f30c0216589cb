within BrakeSqueal.Interfaces;
connector DiscPoint "Point on the disc's pin-side surface: out-of-plane and tangential motion, forces on the disc"
  BrakeSqueal.Units.SI.Position w "Out-of-plane displacement of the disc surface, towards the pin (Python disc.w)";
  BrakeSqueal.Units.SI.Position v "Tangential (theta) displacement of the disc surface, in the disc's direction of rotation (Python disc.v)";
  flow BrakeSqueal.Units.SI.Force f_n "Normal force on the disc, towards the pin, positive into the component (Python disc.f_n)";
  flow BrakeSqueal.Units.SI.Force f_t "Tangential force on the disc, positive into the component (Python disc.f_t)";
  annotation (Documentation(info = "<html><p>Balanced: two potential and two flow variables.
Flows are positive into the component: at the disc they are the forces acting on the disc,
at the contact the reactions (eqs. 4.12-4.17).</p></html>"));
end DiscPoint;
