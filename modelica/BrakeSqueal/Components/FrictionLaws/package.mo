within BrakeSqueal.Components;
package FrictionLaws "Friction laws mu(V) for the replaceable law of LineContact"
  annotation (Documentation(info = "<html><p>Each law extends
<a href=\"modelica://BrakeSqueal.Interfaces.PartialFrictionLaw\">PartialFrictionLaw</a> and calls
its function in <a href=\"modelica://BrakeSqueal.Functions\">Functions</a>; defaults and parameter
checks are those of <code>brakesqueal.components.friction</code>.</p></html>"));
end FrictionLaws;
