within BrakeSqueal;
package Functions "Friction laws and helper functions"
  annotation (Documentation(info = "<html><p>The five friction laws mu(V) of the Python package
(<code>brakesqueal.components.friction</code>): constant (Amontons, Ch. 4), smoothed Coulomb,
Stribeck (eq. 1.5), Pilipchuk-Ibrahim (eq. 1.6) and the thesis law (eq. 5.5); the angular
functions of the disc modes, the pairing matrix of the rotation terms and the contact-line
geometry.</p></html>"));
end Functions;
