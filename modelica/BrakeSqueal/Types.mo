within BrakeSqueal;
package Types "Enumerations"
  type InitialState = enumeration(
      rest "Static equilibrium under the load with the disc at rest and no friction (Sec. 5.4.1)",
      given "Start values of the modal coordinates given by the user (e.g. exported steady sliding state)")
    "How a pin-on-disc model is initialised";
  type ContactLocation = enumeration(
      corner "Contact line on the edge that touches the disc when the pin is inclined (Fig. 4.22 a)",
      neutral_axis "Contact line on the pin's neutral axis (Fig. 4.22 b)")
    "Where the contact line sits on the pin face";
end Types;
