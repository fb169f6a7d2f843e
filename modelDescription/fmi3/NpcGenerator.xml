<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="NpcGenerator" instantiationToken="{0723670c-011f-ada6-e932-56b95aec6925}" description="Control prediction generator of networked predictive control (Liu et al., IFAC 2005): each sample, a packet stamped t with the controls u(t|t)..u(t+N|t) of eq. (21), from a Diophantine output predictor and the nominal controller C u = D e" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="NpcGenerator" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="time" valueReference="85" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed" declaredType="s" min="0" start="1"/>
    <Float64 name="A" valueReference="1" description="Predictor model: coefficient of z^-i in A(z^-1)" causality="parameter" variability="fixed" start="1 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="B" valueReference="10" description="Predictor model: coefficient of z^-i in B(z^-1)" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Int32 name="delay" valueReference="19" description="Predictor model: plant delay d &gt;= 1" causality="parameter" variability="fixed" min="1" start="1"/>
    <Float64 name="C" valueReference="20" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-i in C(z^-1)" causality="parameter" variability="fixed" start="1 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Float64 name="D" valueReference="29" description="Nominal controller C u(t) = D e(t+d): coefficient of z^-i in D(z^-1)" causality="parameter" variability="fixed" start="0 0 0 0 0 0 0 0 0">
      <Dimension start="9"/>
    </Float64>
    <Int32 name="N" valueReference="38" description="Horizon: a packet holds u(t|t)..u(t+N|t); the largest forward delay compensated" causality="parameter" variability="fixed" min="0" max="32" start="25"/>
    <Int32 name="feedbackDelay" valueReference="39" description="Backward delay f: the predictor uses y(t-f) and predicts later outputs" causality="parameter" variability="fixed" min="0" start="0"/>
    <Int32 name="preview" valueReference="40" description="The input r at sample t is the reference for sample t + preview" causality="parameter" variability="fixed" min="0" max="100000" start="0"/>
    <Int32 name="meas.stamp" valueReference="41" description="Stamp s of the newest measurement packet received (-1: none)" causality="input" variability="discrete" start="-1"/>
    <Float64 name="meas.y" valueReference="42" description="Measurement y(s-i)" causality="input" variability="discrete" start="0 0 0 0 0 0 0 0">
      <Dimension start="8"/>
    </Float64>
    <Float64 name="r" valueReference="50" description="Reference r(t + preview)" causality="input" variability="discrete" start="0"/>
    <Int32 name="ctrl.stamp" valueReference="51" description="Stamp of the control packet: the current sample t" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="ctrl.u" valueReference="52" description="Control prediction u(t+i|t) (0 beyond N)" causality="output" variability="discrete" initial="calculated">
      <Dimension start="33"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="51" dependencies="41 42 50"/>
    <Output valueReference="52" dependencies="41 42 50"/>
    <InitialUnknown valueReference="51" dependencies="0 1 10 19 20 29 38 39 40 41 42 50"/>
    <InitialUnknown valueReference="52" dependencies="0 1 10 19 20 29 38 39 40 41 42 50"/>
  </ModelStructure>
</fmiModelDescription>
