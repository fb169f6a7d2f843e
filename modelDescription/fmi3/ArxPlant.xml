<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ArxPlant" instantiationToken="{c2ed58cb-ef60-c2a9-798b-24b9244eeeba}" description="Discrete-time ARX plant A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t) with white Gaussian noise e, eq. (30) of Liu et al. (IFAC 2005)" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ArxPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="s" quantity="Time" unit="s"/>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notable events of a step: packets ignored, fallback engaged or released"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="33" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed" declaredType="s" min="0" start="1"/>
    <Float64 name="A" valueReference="1" description="Coefficient of z^-i in A(z^-1)" causality="parameter" variability="fixed" start="1 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="B" valueReference="10" description="Coefficient of z^-i in B(z^-1)" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Int32 name="delay" valueReference="19" description="Plant delay d &gt;= 1 in samples" causality="parameter" variability="fixed" min="1" start="1"/>
    <Float64 name="y0" valueReference="20" description="Initial output y(-i) (y0[0] is y(0))" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="noiseStd" valueReference="29" description="Standard deviation of the white noise e(t)" causality="parameter" variability="fixed" min="0" start="0"/>
    <Int32 name="seed" valueReference="30" description="Seed of the noise" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="u" valueReference="31" description="Control input u(t)" causality="input" variability="discrete" start="0"/>
    <Float64 name="y" valueReference="32" description="Plant output y(t); does not depend on u(t)" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="32" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies="0 1 10 19 20 29 30"/>
  </ModelStructure>
</fmiModelDescription>
