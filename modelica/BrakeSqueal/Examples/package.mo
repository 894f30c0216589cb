within BrakeSqueal;
package Examples "Pin-on-disc examples: the default scenario (thesis Fig. 5.5) linear and nonlinear, a mistuned disc, free disc and pin"
  annotation (Documentation(info = "<html><p><code>Fig5_5Tuned</code> and
<code>Fig5_10Mistuned40g</code> are written by <code>brakesqueal export-modelica</code> from
<code>scenarios/fig5_5_tuned.toml</code> and <code>scenarios/fig5_10_mistuned_40g.toml</code>
(see modelica/README.md); <code>FreeDisc</code> and <code>FreePin</code> are the free
components of the default scenario.</p></html>"));
end Examples;
