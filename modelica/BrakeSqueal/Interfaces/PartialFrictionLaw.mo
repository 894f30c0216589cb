within BrakeSqueal.Interfaces;
partial model PartialFrictionLaw "Friction coefficient mu(V) of the normalised relative velocity V = V_rel / V0 (Sec. 5.2.2)"
  input BrakeSqueal.Units.SI.PerUnit V "Normalised relative velocity V_rel / V0";
  output BrakeSqueal.Units.SI.PerUnit mu "Friction coefficient";
  annotation (Documentation(info = "<html><p>One contact node. Extensions set <code>mu</code>
from <code>V</code>; see <a href=\"modelica://BrakeSqueal.Functions\">Functions</a> for the five laws.</p></html>"));
end PartialFrictionLaw;
