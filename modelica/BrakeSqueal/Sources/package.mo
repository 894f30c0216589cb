within BrakeSqueal;
package Sources "Drive speed profiles and the static load"
end Sources;
