<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ArxPlant" guid="{e7c8bb18-9a29-1615-3e40-303542b114ae}" description="Discrete-time ARX plant A(z^-1) y(t) = z^-d B(z^-1) u(t) + e(t) with white Gaussian noise e, eq. (30) of Liu et al. (IFAC 2005). Decoupled timing: no output depends on an input of the same communication point, so any master computes the same" version="0.1.0" generationTool="fmu-npc 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ArxPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="false" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Notable events of a step: packets ignored, fallback engaged or released"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logStatusWarning" description="Warnings (always reported, whatever the logging settings)"/>
    <Category name="logStatusError" description="Errors, each naming the function, the variable or parameter and the rule (always reported, whatever the logging settings)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="100" stepSize="1"/>
  <ModelVariables>
    <ScalarVariable name="Ts" valueReference="0" description="Sample period: the FMU samples every Ts seconds after the start" causality="parameter" variability="fixed">
      <Real start="1" unit="s" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[0]" valueReference="1" description="Coefficient of z^-0 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="1"/>
    </ScalarVariable>
    <ScalarVariable name="A[1]" valueReference="2" description="Coefficient of z^-1 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[2]" valueReference="3" description="Coefficient of z^-2 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[3]" valueReference="4" description="Coefficient of z^-3 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[4]" valueReference="5" description="Coefficient of z^-4 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[5]" valueReference="6" description="Coefficient of z^-5 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[6]" valueReference="7" description="Coefficient of z^-6 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[7]" valueReference="8" description="Coefficient of z^-7 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="A[8]" valueReference="9" description="Coefficient of z^-8 in A(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[0]" valueReference="10" description="Coefficient of z^-0 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[1]" valueReference="11" description="Coefficient of z^-1 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[2]" valueReference="12" description="Coefficient of z^-2 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[3]" valueReference="13" description="Coefficient of z^-3 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[4]" valueReference="14" description="Coefficient of z^-4 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[5]" valueReference="15" description="Coefficient of z^-5 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[6]" valueReference="16" description="Coefficient of z^-6 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[7]" valueReference="17" description="Coefficient of z^-7 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="B[8]" valueReference="18" description="Coefficient of z^-8 in B(z^-1)" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="delay" valueReference="19" description="Plant delay d &gt;= 1 in samples" causality="parameter" variability="fixed">
      <Integer start="1" min="1"/>
    </ScalarVariable>
    <ScalarVariable name="y0[0]" valueReference="20" description="Initial output y(-0) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[1]" valueReference="21" description="Initial output y(-1) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[2]" valueReference="22" description="Initial output y(-2) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[3]" valueReference="23" description="Initial output y(-3) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[4]" valueReference="24" description="Initial output y(-4) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[5]" valueReference="25" description="Initial output y(-5) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[6]" valueReference="26" description="Initial output y(-6) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[7]" valueReference="27" description="Initial output y(-7) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y0[8]" valueReference="28" description="Initial output y(-8) (y0[0] is y(0))" causality="parameter" variability="fixed">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="noiseStd" valueReference="29" description="Standard deviation of the white noise e(t)" causality="parameter" variability="fixed">
      <Real start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="30" description="Seed of the noise" causality="parameter" variability="fixed">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="31" description="Control input u(t)" causality="input" variability="discrete">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="32" description="Plant output y(t); does not depend on u(t)" causality="output" variability="discrete" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="33" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="33" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
