<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="NpcCompensator" instantiationToken="{70eeb9a3-2a11-196b-c2e9-6f0625926400}" description="Network delay compensator of networked predictive control (Liu et al., IFAC 2005): applies u(t|s) of the newest control packet s (eq. 23) and sends the measurement packet" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="NpcCompensator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="time" valueReference="52" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed" declaredType="s" min="0" start="1"/>
    <Int32 name="N" valueReference="1" description="Horizon of the control packets: u[0..N] hold predictions" causality="parameter" variability="fixed" min="0" max="32" start="25"/>
    <Float64 name="uDefault" valueReference="2" description="Control applied by fallback 2, and before any packet" causality="parameter" variability="fixed" start="0"/>
    <Int32 name="fallback" valueReference="3" description="When no prediction covers t: 0 hold the last u, 1 the packet&apos;s u[N], 2 uDefault" causality="parameter" variability="fixed" min="0" max="2" start="0"/>
    <Int32 name="ctrl.stamp" valueReference="4" description="Stamp s of the newest control packet received (-1: none)" causality="input" variability="discrete" start="-1"/>
    <Float64 name="ctrl.u" valueReference="5" description="Control prediction u(s+i|s)" causality="input" variability="discrete" start="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0">
      <Dimension start="33"/>
    </Float64>
    <Float64 name="y" valueReference="38" description="Plant output y(t)" causality="input" variability="discrete" start="0"/>
    <Float64 name="u" valueReference="39" description="Control applied: u(t|s) of the buffered packet, or the fallback" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="age" valueReference="40" description="t - s of the buffered packet (-1: none)" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="starved" valueReference="41" description="No packet yet, or the buffered one is older than N: the fallback is in use" causality="output" variability="discrete" initial="calculated"/>
    <Int32 name="meas.stamp" valueReference="42" description="Stamp of the measurement packet: the current sample t" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="meas.y" valueReference="43" description="Measurement y(t-i) (0 before the start)" causality="output" variability="discrete" initial="calculated">
      <Dimension start="8"/>
    </Float64>
    <Boolean name="compensate" valueReference="51" description="true: apply the prediction u(t|s) for now (eq. 23); false: the newest packet&apos;s u(s|s) whatever its age (plain networked control)" causality="parameter" variability="fixed" start="true"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="39" dependencies="4 5"/>
    <Output valueReference="40" dependencies="4 5"/>
    <Output valueReference="41" dependencies="4 5"/>
    <Output valueReference="42" dependencies="38"/>
    <Output valueReference="43" dependencies="38"/>
    <InitialUnknown valueReference="39" dependencies="0 1 2 3 4 5 51"/>
    <InitialUnknown valueReference="40" dependencies="0 1 2 3 4 5 51"/>
    <InitialUnknown valueReference="41" dependencies="0 1 2 3 4 5 51"/>
    <InitialUnknown valueReference="42" dependencies="0 1 2 3 38 51"/>
    <InitialUnknown valueReference="43" dependencies="0 1 2 3 38 51"/>
  </ModelStructure>
</fmiModelDescription>
