<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ContinuousPlant" instantiationToken="{52133d04-f148-0726-979c-ef0fc4be3be9}" description="Continuous-time SISO plant G(s) = num(s) / den(s), strictly proper, of order up to 8, starting at rest; the input is held between communication points and the state advances exactly (zero-order hold, matrix exponential). Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ContinuousPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" quantity="Time" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="None: the plant reports no events"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="20" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="num" valueReference="0" description="Coefficient of s^i in the numerator num(s)" causality="parameter" variability="fixed" start="1 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="den" valueReference="9" description="Coefficient of s^i in the denominator den(s); the order is the highest i with den[i] != 0" causality="parameter" variability="fixed" start="1 1 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="u" valueReference="18" description="Input u(t), held from one communication point to the next" causality="input" variability="continuous" start="0"/>
    <Float64 name="y" valueReference="19" description="Output y(t); does not depend on u(t) (G is strictly proper)" causality="output" variability="continuous" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="19" dependencies=""/>
    <InitialUnknown valueReference="19" dependencies="0 9"/>
  </ModelStructure>
</fmiModelDescription>
