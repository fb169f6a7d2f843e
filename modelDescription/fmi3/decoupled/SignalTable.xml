<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SignalTable" instantiationToken="{254978df-d5d7-ac1e-b9e5-94cec9bb0279}" description="A signal read from a table file: at each sample, the value of the last row at or before the sample&apos;s time from the start (0 before the first row, and without a table). Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="SignalTable" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="false" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="time" valueReference="3" description="Simulation time" causality="independent" variability="continuous" declaredType="s"/>
    <Float64 name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed" declaredType="s" min="0" start="1"/>
    <String name="table" valueReference="1" description="Table file (CSV): a header &apos;time,...&apos;, then rows &apos;time,value&apos;, times in seconds from the start, increasing; relative to the FMU&apos;s resources folder. Empty: y = 0" causality="parameter" variability="fixed">
      <Start value=""/>
    </String>
    <Float64 name="y" valueReference="2" description="The value of the last row at or before this sample&apos;s time" causality="output" variability="discrete" initial="calculated"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <InitialUnknown valueReference="2" dependencies="0 1"/>
  </ModelStructure>
</fmiModelDescription>
