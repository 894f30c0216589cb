within BrakeSqueal;
package Records "Parameter records"
end Records;
