within BrakeSqueal.Examples;
package Fig5_10Mistuned40g "Scenario fig5_10_mistuned_40g, exported by brakesqueal export-modelica"
  annotation (Documentation(info = "<html><p>40 g mistuning mass at the rim, 4 rev/min (Fig. 5.10-5.11)</p></html>"));
end Fig5_10Mistuned40g;
