within BrakeSqueal.Examples;
package Fig5_5Tuned "Scenario fig5_5_tuned, exported by brakesqueal export-modelica"
  annotation (Documentation(info = "<html><p>Tuned disc, 4 rev/min, k_n 2.9 GN/m^2, c_n 19 kNs/m^2, N 98 N, 8 deg leaning (Fig. 5.5)</p></html>"));
end Fig5_5Tuned;
